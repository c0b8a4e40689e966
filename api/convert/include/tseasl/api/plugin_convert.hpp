#pragma once
// Conversions between the plugin SDK's results (sdk/plugin) and their messages: both directions
// in one place, used by the server (encoding) and the CLI (decoding a server's Plan answer into
// what offline planning gives). A separate target from api_convert, which needs only sdk/core.

#include "tseasl/plugin/arbiter.hpp"
#include "tseasl/plugin/search_space.hpp"
#include "tseasl/v1/planning.pb.h"

namespace tseasl::api {

/// Search statistics (and the search sets when recorded). An infinite eps is sent as 0.
void toMessage(const plugin::PlanResult& plan, v1::SearchStats& out);
void toMessage(const plugin::Decision& decision, v1::Decision& out);

/// A Plan call's answer as the PlanResult that planned it (eps 0 back to infinity).
[[nodiscard]] plugin::PlanResult planResultFromMessage(const v1::PlanResponse& response);

}  // namespace tseasl::api
