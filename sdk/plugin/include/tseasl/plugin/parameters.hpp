#pragma once
// Plugin parameters: every plugin describes its parameters (name, type, default, range, meaning);
// the host validates a configuration against the description before applying it, so that
// unknown keys, wrong types and out-of-range values are errors naming the key.

#include "tseasl/plugin/status.hpp"

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace tseasl::plugin {

using ParameterValue = std::variant<bool, std::int64_t, double, std::string, std::vector<double>>;
using ParameterMap = std::map<std::string, ParameterValue>;

enum class ParameterType { kBool, kInt, kDouble, kString, kDoubleList };

struct ParameterDescription {
  std::string name;
  ParameterType type = ParameterType::kDouble;
  ParameterValue default_value;
  std::string description;    ///< what it means, with its unit
  std::optional<double> min;  ///< inclusive bounds for numbers (and list elements)
  std::optional<double> max;
  std::vector<std::string> choices;  ///< allowed values of a string parameter (empty: any)
};

[[nodiscard]] const char* toString(ParameterType type);
[[nodiscard]] std::string toString(const ParameterValue& value);

/// Checks values against descriptions: unknown keys (listing the known ones), wrong types (an
/// integer is accepted for a double), out-of-range numbers, strings outside the choices.
[[nodiscard]] Status validateParameters(const std::vector<ParameterDescription>& descriptions,
                                        const ParameterMap& values);

/// Values resolved against descriptions: what was given, else the default. Construct only from
/// validated values; a getter of the wrong type or an undeclared name throws tseasl::Error.
class ResolvedParameters {
 public:
  ResolvedParameters(const std::vector<ParameterDescription>& descriptions, const ParameterMap& values);

  [[nodiscard]] bool getBool(const std::string& name) const;
  [[nodiscard]] std::int64_t getInt(const std::string& name) const;
  [[nodiscard]] double getDouble(const std::string& name) const;
  [[nodiscard]] std::string getString(const std::string& name) const;
  [[nodiscard]] std::vector<double> getDoubleList(const std::string& name) const;
  [[nodiscard]] const ParameterMap& values() const { return values_; }

 private:
  [[nodiscard]] const ParameterValue& find(const std::string& name) const;
  ParameterMap values_;
};

}  // namespace tseasl::plugin
