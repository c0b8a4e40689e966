// tseasl plan: plan on a map with a search-space plugin, print a summary (or JSON), draw it.

#include "commands.hpp"
#include "setup.hpp"

#include "tseasl/api/plugin_convert.hpp"
#include "tseasl/client/channel_flags.hpp"
#include "tseasl/client/client.hpp"
#include "tseasl/core/error.hpp"
#include "tseasl/core/map_io.hpp"
#include "tseasl/core/map_ops.hpp"
#include "tseasl/core/render.hpp"
#include "tseasl/core/terrain.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <iomanip>
#include <iostream>
#include <limits>
#include <memory>

namespace tseasl::cli {

namespace {

struct PlanOptions {
  SetupOptions setup;
  std::string map;
  std::string elevation;
  std::string start;
  std::string goal;
  double start_speed = 0.0;
  double resolution = 0.0;
  std::string png;
  bool show_search = false;
  bool json = false;
  bool json_trajectory = false;
  std::string server;  ///< plan through a server instead of offline
  client::ChannelOptions channel;
  std::string profile = "default";
};

void drawPicture(const PlanOptions& o, const CostMap& map, const RobotModel& robot,
                 const plugin::PlanRequest& req, const plugin::PlanResult& res) {
  const int scale = std::max(1, 900 / std::max(map.width(), map.height()));
  MapCanvas canvas(map, robot.inscribedRadius(), scale);
  if (o.show_search) {
    canvas.drawPoints(res.closed_nodes, colors::kBlue, 1);
    canvas.drawPoints(res.open_nodes, colors::kRed, 1);
  }
  if (res.found) canvas.drawTrajectory(res.trajectory, colors::kBlack, 2);
  auto footprintAt = [&robot](const Pose2& p) {
    std::vector<Vec2> out;
    for (const auto& v : robot.footprint) {
      out.emplace_back(p.x + std::cos(p.yaw) * v.x() - std::sin(p.yaw) * v.y(),
                       p.y + std::sin(p.yaw) * v.x() + std::cos(p.yaw) * v.y());
    }
    return out;
  };
  canvas.drawPolygon(footprintAt(req.start.pose), colors::kGreen, 2);
  canvas.drawPolygon(footprintAt(req.goal), colors::kOrange, 2);
  std::ostringstream label;
  label << std::fixed << std::setprecision(2);
  if (res.found) {
    label << "duration " << res.trajectory.duration() << " s, length " << res.trajectory.length() << " m";
    if (!res.trajectory.forwardOnly()) {
      label << " (" << res.trajectory.reverseLength() << " m reverse, dashed; "
            << res.trajectory.turnsInPlace() << " turns in place, rings)";
    }
    label << ", " << res.planning_ms << " ms";
  } else {
    label << "no path";
  }
  canvas.drawText(label.str(), 8, 18, colors::kBlack, 0.5);
  canvas.save(o.png);
}

}  // namespace

Runner addPlanCommand(CLI::App& app) {
  auto opt = std::make_shared<PlanOptions>();
  auto* cmd = app.add_subcommand("plan", "Plan a trajectory on a map with a search-space plugin");
  cmd->add_option("--map", opt->map, "Map: ROS map_server .yaml or Moving AI .map")->required();
  cmd->add_option("--elevation", opt->elevation,
                  "Ground elevation: a .yaml as ../shared/data/terrain's (16-bit PNG between elevation_min "
                  "and elevation_max), resampled bilinearly onto the map's cells");
  cmd->add_option("--start", opt->start, "Start pose x,y,yaw (m, m, rad) in the map frame")->required();
  cmd->add_option("--goal", opt->goal, "Goal pose x,y,yaw (m, m, rad)")->required();
  cmd->add_option("--start-speed", opt->start_speed, "Robot speed at the start (m/s, negative reversing)");
  cmd->add_option("--search-space", opt->setup.search_space,
                  "Search space: a plugin type, or with --config an id in its search_spaces")
      ->capture_default_str();
  cmd->add_option("--config", opt->setup.config, "YAML configuration (search_spaces, robots, plugin_dirs)");
  cmd->add_option("--robot", opt->setup.robot, "Robot id in the configuration");
  cmd->add_option("--set", opt->setup.overrides, "Override a search-space parameter: key=value (repeatable)");
  cmd->add_option("--plugin-dir", opt->setup.plugin_dirs, "Extra plugin directory (repeatable)");
  cmd->add_option("--resolution", opt->resolution, "Resample the map to this resolution first (m/cell)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--png", opt->png, "Write a picture of the plan");
  cmd->add_flag("--show-search", opt->show_search, "Draw closed (blue) and open (red) nodes in the picture");
  cmd->add_flag("--json", opt->json, "Print one JSON object instead of the summary");
  cmd->add_flag("--json-trajectory", opt->json_trajectory, "Include the trajectory's points in the JSON");
  cmd->add_option("--server", opt->server, "Plan through a tseasl-server at host:port instead of offline");
  cmd->add_option("--profile", opt->profile, "With --server: the server's profile whose search space plans")
      ->capture_default_str();
  client::addChannelFlags(*cmd, opt->channel);
  return [opt] {
    const PoseArg start = parsePoseArg(opt->start, "--start");
    const PoseArg goal = parsePoseArg(opt->goal, "--goal");
    CostMap loaded = loadMap(opt->map);
    if (opt->resolution > 0.0 && std::abs(opt->resolution - loaded.resolution()) > 1e-12) {
      loaded = resampleConservative(loaded, opt->resolution);
    }
    if (!opt->elevation.empty()) setElevationFrom(loaded, loadElevation(opt->elevation));
    auto map = std::make_shared<const CostMap>(std::move(loaded));
    plugin::PlanRequest req;
    req.map = map;
    req.start = {{start.x, start.y, start.yaw}, opt->start_speed};
    req.goal = {goal.x, goal.y, goal.yaw};
    req.record_search_sets = opt->show_search && !opt->png.empty();
    plugin::PlanResult res;
    bool collision_free = false;
    SearchSpaceSetup setup;
    if (!opt->server.empty()) {
      // The same plan through the server's profile; the output is the offline one.
      client::Client client(opt->server, opt->channel);
      v1::PlanRequest request;
      request.set_profile(opt->profile);
      api::toMessage(*map, *request.mutable_map());
      api::toMessage(req.start, *request.mutable_start());
      api::toMessage(req.goal, *request.mutable_goal());
      request.set_record_search_sets(req.record_search_sets);
      api::toMessage(req.motions,
                     *request.mutable_motions());  // every motion the robot model has, as offline
      v1::PlanResponse response;
      if (auto st = client.plan(request, response); !st.ok()) throw Error(opt->server + ": " + st.toString());
      res = api::planResultFromMessage(response);
      collision_free = response.collision_free();
      setup.id = response.search_space();
      setup.type = response.plugin();
      setup.robot = RobotModel::warthog();
    } else {
      setup = setupSearchSpace(opt->setup);
      auto context = host::makeContext(setup.space);
      if (auto st = context->plan(req, StopCondition{}, res); !st.ok()) throw Error(st.message);
      if (res.found) {
        PathEvaluation check;
        if (auto st = context->evaluate({map, res.trajectory, opt->start_speed}, check); !st.ok())
          throw Error(st.message);
        collision_free = check.collision_free;
      }
    }
    // The attitude along the plan on the map's elevation, against the robot's limits whatever the
    // search space knew of them.
    PathEvaluation attitude;
    if (res.found && map->hasElevation()) {
      attitude =
          evaluatePath(res.trajectory, opt->start_speed,
                       CollisionChecker(map, setup.robot, UnknownCellPolicy{}, /*terrain_aware=*/true));
    }
    const bool has_ground = res.found && map->hasElevation();
    const std::string status = res.found ? "ok" : (res.no_path ? "no_path" : "stopped");
    if (opt->json) {
      nlohmann::json j;
      j["status"] = status;
      j["search_space"] = setup.id;
      j["plugin"] = setup.type;
      j["map"] = opt->map;
      j["resolution"] = map->resolution();
      j["start"] = {start.x, start.y, start.yaw};
      j["goal"] = {goal.x, goal.y, goal.yaw};
      const auto ifFound = [&](auto value) {
        return res.found ? nlohmann::json(value) : nlohmann::json(nullptr);
      };
      j["duration_s"] = ifFound(res.trajectory.duration());
      j["cost_s"] = ifFound(res.cost);
      j["length_m"] = ifFound(res.trajectory.length());
      j["reverse_m"] = ifFound(res.trajectory.reverseLength());
      j["turns_in_place"] = ifFound(res.trajectory.turnsInPlace());
      j["first_solution_ms"] = res.found ? nlohmann::json(res.first_solution_ms) : nlohmann::json(nullptr);
      j["planning_ms"] = res.planning_ms;
      j["heuristic_ms"] = res.heuristic_ms;
      j["heuristic_search"] = res.heuristic_search;
      j["context_bytes"] = res.context_bytes;
      j["expansions"] = res.expansions;
      j["collision_free"] = collision_free;
      const auto ifGround = [&](auto value) {
        return has_ground ? nlohmann::json(value) : nlohmann::json(nullptr);
      };
      j["elevation"] = map->hasElevation();
      j["max_roll_deg"] = ifGround(toDegrees(attitude.max_abs_roll));
      j["max_pitch_deg"] = ifGround(toDegrees(attitude.max_abs_pitch));
      j["attitude_ok"] = ifGround(attitude.attitude_ok);
      // The plan's path driven under the robot's real limits on this ground (whatever the search
      // space knew of it): null when it goes beyond the attitude limits.
      j["ground_duration_s"] = has_ground && attitude.attitude_ok && std::isfinite(attitude.duration)
                                   ? nlohmann::json(attitude.duration)
                                   : nlohmann::json(nullptr);
      j["stop_reason"] = toString(res.stop);
      j["final_eps"] = std::isfinite(res.final_eps) ? nlohmann::json(res.final_eps) : nlohmann::json(nullptr);
      nlohmann::json sols = nlohmann::json::array();
      for (const auto& s : res.solutions) {
        sols.push_back({{"eps", std::isfinite(s.eps) ? nlohmann::json(s.eps) : nlohmann::json(nullptr)},
                        {"cost_s", s.cost},
                        {"expansions", s.expansions},
                        {"time_ms", s.time_ms}});
      }
      j["solutions"] = sols;
      if (opt->json_trajectory) {
        nlohmann::json pts = nlohmann::json::array();
        for (const auto& p : res.trajectory.points)
          pts.push_back(
              {p.x, p.y, p.yaw, p.kappa, p.s, p.v, p.t, p.omega, toString(p.direction), p.roll, p.pitch});
        j["trajectory"] = {
            {"fields", {"x", "y", "yaw", "kappa", "s", "v", "t", "omega", "direction", "roll", "pitch"}},
            {"points", pts}};
      }
      std::cout << j.dump() << "\n";
    } else {
      std::cout << std::fixed << std::setprecision(2);
      std::cout << "search space  " << setup.id << " (" << setup.type << ") on " << map->width() << " x "
                << map->height() << " cells at " << map->resolution() << " m\n";
      if (res.found) {
        std::cout << "status        ok, collision " << (collision_free ? "free" : "IN COLLISION") << "\n"
                  << "duration      " << res.trajectory.duration() << " s (cost " << res.cost << " s)\n"
                  << "length        " << res.trajectory.length() << " m (" << res.trajectory.reverseLength()
                  << " m in reverse, " << res.trajectory.turnsInPlace() << " turns in place)\n";
        if (has_ground) {
          std::cout << "attitude      max roll " << toDegrees(attitude.max_abs_roll) << " deg, max pitch "
                    << toDegrees(attitude.max_abs_pitch)
                    << " deg: " << (attitude.attitude_ok ? "within the limits" : "BEYOND THE LIMITS") << " ("
                    << toDegrees(setup.robot.terrain.max_roll) << ", "
                    << toDegrees(setup.robot.terrain.max_pitch) << ")\n";
        }
        std::cout << "first sol.    " << res.first_solution_ms << " ms (eps " << res.solutions.front().eps
                  << ")\n"
                  << "planning      " << res.planning_ms << " ms (final eps " << res.final_eps << ", "
                  << res.solutions.size() << " solutions"
                  << (res.stop != StopReason::kNone ? std::string(", stopped: ") + toString(res.stop)
                                                    : std::string())
                  << ")\n";
      } else {
        std::cout << "status        "
                  << (res.no_path ? "no path to the goal"
                                  : std::string("stopped before a solution: ") + toString(res.stop))
                  << "\nplanning      " << res.planning_ms << " ms\n";
      }
      std::cout << "expansions    " << res.expansions << "\n";
    }
    if (!opt->png.empty()) {
      drawPicture(*opt, *map, setup.robot, req, res);
      if (!opt->json) std::cout << "picture       " << opt->png << "\n";
    }
    return res.found ? 0 : 1;
  };
}

}  // namespace tseasl::cli
