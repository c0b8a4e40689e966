#include "tseasl/warthog/adapter.hpp"

#include "tseasl/core/error.hpp"

#include "tseasl/warthog/grid_conversion.hpp"

#include <yaml-cpp/yaml.h>

#include <set>
#include <thread>

namespace tseasl::warthog {

AdapterConfig loadAdapterConfig(const std::filesystem::path& file) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(file.string());
  } catch (const YAML::Exception& e) {
    throw Error(file.string() + ": " + e.what());
  }
  AdapterConfig c;
  if (!root || root.IsNull()) return c;
  if (!root.IsMap()) throw Error(file.string() + ": must be a mapping");
  const std::map<std::string, std::string*> strings = {{"server", &c.server},
                                                       {"robot_id", &c.robot_id},
                                                       {"profile", &c.profile},
                                                       {"odometry_topic", &c.odometry_topic},
                                                       {"costmap_topic", &c.costmap_topic},
                                                       {"costmap_updates_topic", &c.costmap_updates_topic},
                                                       {"goal_topic", &c.goal_topic},
                                                       {"estop_topic", &c.estop_topic},
                                                       {"path_topic", &c.path_topic},
                                                       {"trajectory_topic", &c.trajectory_topic},
                                                       {"cmd_vel_topic", &c.cmd_vel_topic},
                                                       {"elevation_topic", &c.elevation_topic},
                                                       {"odom_frame", &c.odom_frame},
                                                       {"tls_ca", &c.channel.ca_file},
                                                       {"tls_cert", &c.channel.cert_file},
                                                       {"tls_key", &c.channel.key_file},
                                                       {"tls_server_name", &c.channel.server_name},
                                                       {"token_file", &c.channel.token_file},
                                                       {"base_frame", &c.base_frame}};
  const std::map<std::string, std::pair<double*, std::pair<double, double>>> numbers = {
      {"state_rate_hz", {&c.state_rate_hz, {0.1, 100.0}}},
      {"planning_rate_hz", {&c.planning_rate_hz, {0.05, 20.0}}},
      {"control_rate_hz", {&c.control_rate_hz, {1.0, 200.0}}},
      {"cycle_deadline_ms", {&c.cycle_deadline_ms, {0.0, 60000.0}}},
      {"staleness_s", {&c.staleness_s, {0.1, 60.0}}},
      {"reconnect_initial_s", {&c.reconnect_initial_s, {0.05, 60.0}}},
      {"reconnect_max_s", {&c.reconnect_max_s, {0.05, 600.0}}},
      {"max_speed", {&c.robot.max_speed, {0.01, 5.0}}},
      {"max_accel", {&c.robot.max_accel, {0.01, 10.0}}},
      {"max_decel", {&c.robot.max_decel, {0.01, 10.0}}},
      {"max_lateral_accel", {&c.robot.max_lateral_accel, {0.01, 10.0}}},
      {"max_yaw_rate", {&c.robot.max_yaw_rate, {0.01, 4.0}}},
      {"max_yaw_accel", {&c.robot.max_yaw_accel, {0.01, 20.0}}},
      {"reverse_max_speed", {&c.robot.reverse.max_speed, {0.01, 5.0}}},
      {"min_turning_radius", {&c.robot.min_turning_radius, {0.0, 50.0}}}};
  for (const auto& kv : root) {
    const auto key = kv.first.as<std::string>();
    const std::string where = file.string() + ": " + key;
    try {
      if (auto s = strings.find(key); s != strings.end()) {
        *s->second = kv.second.as<std::string>();
      } else if (auto n = numbers.find(key); n != numbers.end()) {
        const double v = kv.second.as<double>();
        const auto [lo, hi] = n->second.second;
        if (!(v >= lo && v <= hi)) {
          throw Error(where + ": " + std::to_string(v) + " is outside [" + std::to_string(lo) + ", " +
                      std::to_string(hi) + "]");
        }
        *n->second.first = v;
      } else if (key == "tls") {
        c.channel.tls = kv.second.as<bool>();
      } else if (key == "track") {
        c.track = kv.second.as<bool>();
      } else if (key == "reverse") {
        c.motions.reverse = kv.second.as<bool>();
      } else if (key == "turn_in_place") {
        c.motions.turn_in_place = kv.second.as<bool>();
      } else {
        throw Error(where + ": unknown key");
      }
    } catch (const YAML::Exception&) {
      throw Error(where + ": wrong type");
    }
  }
  return c;
}

Adapter::Adapter(AdapterConfig config)
    : config_(std::move(config)), client_(config_.server, config_.channel), tracker_(config_.robot) {
  RosTopics t{config_.odometry_topic,   config_.costmap_topic, config_.costmap_updates_topic,
              config_.goal_topic,       config_.estop_topic,   config_.path_topic,
              config_.trajectory_topic, config_.cmd_vel_topic, config_.track,
              config_.elevation_topic};
  RosCallbacks cb{[this](const OdometryData& m) { onOdometry(m); },
                  [this](const GridData& m) { onCostmap(m); },
                  [this](const GridUpdateData& m) { onCostmapUpdate(m); },
                  [this](const GoalData& m) { onGoal(m); },
                  [this](bool e) { onEstop(e); },
                  [this](const ImageData& m) { onElevation(m); }};
  ros_ = std::make_unique<RosIo>(t, std::move(cb));
}

void Adapter::onOdometry(const OdometryData& m) {
  if (m.frame != config_.odom_frame) {
    RosIo::warn("odometry in frame '" + m.frame + "', expected '" + config_.odom_frame + "': ignored");
    return;
  }
  std::lock_guard lock(mutex_);
  state_ = RobotState{{m.x, m.y, m.yaw}, m.v};  // negative while reversing
}

void Adapter::onCostmap(const GridData& m) {
  if (m.frame != config_.odom_frame) {
    RosIo::warn("cost map in frame '" + m.frame + "', but odometry is in '" + config_.odom_frame +
                "': ignored");
    return;
  }
  try {
    CostMap map = fromGrid(m);
    std::lock_guard lock(mutex_);
    grid_ = map.info();
    pending_window_ = std::move(map);  // a rolling window moves: each grid replaces the last
    pending_updates_.clear();
  } catch (const Error& e) {
    RosIo::warn(std::string("cost map ignored: ") + e.what());
  }
}

void Adapter::onElevation(const ImageData& m) {
  std::lock_guard lock(mutex_);
  if (!grid_) return;  // an image is read against the cost map it belongs to
  if (m.frame != grid_->frame_id) {
    RosIo::warn("elevation in frame '" + m.frame + "', grid in '" + grid_->frame_id + "': ignored");
    return;
  }
  try {
    pending_elevation_.emplace(*grid_, elevationFromImage(m, *grid_));
  } catch (const Error& e) {
    RosIo::warn(std::string("elevation ignored: ") + e.what());
  }
}

void Adapter::onCostmapUpdate(const GridUpdateData& m) {
  std::lock_guard lock(mutex_);
  if (!grid_) return;
  if (m.frame != grid_->frame_id) {
    RosIo::warn("cost map update in frame '" + m.frame + "', grid in '" + grid_->frame_id + "': ignored");
    return;
  }
  try {
    pending_updates_.push_back(fromGridUpdate(m, *grid_));
  } catch (const Error& e) {
    RosIo::warn(std::string("cost map update ignored: ") + e.what());
  }
}

void Adapter::onGoal(const GoalData& m) {
  if (m.frame != config_.odom_frame) {
    RosIo::warn("goal in frame '" + m.frame + "', expected '" + config_.odom_frame +
                "' (no TF lookup): ignored");
    return;
  }
  std::lock_guard lock(mutex_);
  goal_ = Pose2{m.x, m.y, m.yaw};
  ++goal_id_;
  goal_dirty_ = true;
  RosIo::info("new goal (" + std::to_string(m.x) + ", " + std::to_string(m.y) + ")");
}

void Adapter::onEstop(bool engaged) {
  std::lock_guard lock(mutex_);
  if (engaged && !estop_) {
    // An external local planner follows the path: an empty one stops it too, not only cmd_vel.
    RosIo::warn("e-stop ENGAGED: an empty path, no commands, no trajectories until it is released");
    publishTrajectory({}, RosIo::now());
    tracker_.follow({});
  } else if (!engaged && estop_) {
    RosIo::warn("e-stop released: trajectories from the next cycle");
  }
  estop_ = engaged;
}

void Adapter::connectLoop() {
  client::SessionOptions options(config_.motions);
  options.resume.initial_backoff =
      std::chrono::milliseconds(static_cast<int>(config_.reconnect_initial_s * 1000));
  options.resume.max_backoff = std::chrono::milliseconds(static_cast<int>(config_.reconnect_max_s * 1000));
  // Each hello waits for the connection this long; rounds go on until ROS shuts down.
  options.resume.attempt_timeout = std::chrono::seconds(2);
  options.resume.give_up_after = std::chrono::seconds(2);
  const auto give_up_backoff = std::chrono::milliseconds(static_cast<int>(config_.reconnect_max_s * 1000));
  for (;;) {
    {
      std::unique_lock lock(mutex_);
      reconnect_.wait(lock, [this] { return stopping_ || !connected_; });
      if (stopping_) return;
    }
    // Nothing here holds the lock: the control loop goes on without the session meanwhile.
    client::CallStatus st;
    std::unique_ptr<client::Session> opened;
    if (!session_) {
      st = client_.tryNavigate(config_.robot_id, config_.profile, opened, options,
                               options.resume.attempt_timeout);
    } else {
      // A restarted server or another replica: the same robot id, the map, state and goal
      // resent, and the trajectory the robot follows as the resume record.
      st = session_->resume();
    }
    std::unique_lock lock(mutex_);
    if (stopping_) return;
    if (st.ok()) {
      if (opened) {
        session_ = std::move(opened);
        region_sent_ = false;  // a new session starts without a map
      }
      RosIo::info("connected to " + session_->address() + " (" + session_->helloAck().server_id() + ") as '" +
                  config_.robot_id + "' (profile " + config_.profile + ")" +
                  (session_->resumes() > 0 ? ", resumed" : ""));
      outstanding_ = 0;
      connected_ = true;
      continue;
    }
    RosIo::warn("server " + config_.server + " unavailable (" + st.toString() + "); still trying");
    // Not worth retrying at once (a refusal that would repeat): wait before the next round.
    if (!client::isResumable(st)) reconnect_.wait_for(lock, give_up_backoff, [this] { return stopping_; });
  }
}

bool Adapter::sessionUsable() {
  if (!connected_) return false;
  if (!session_->ended()) return true;
  RosIo::warn("the stream to the server ended (" + session_->ended()->toString() + "): resuming");
  connected_ = false;
  reconnect_.notify_all();
  return false;
}

void Adapter::publishTrajectory(const Trajectory& t, double start) {
  ros_->publishTrajectory(toPathPoints(t), config_.odom_frame, config_.base_frame, start);
}

void Adapter::sent(const client::CallStatus& status, const char* what) {
  if (!status.ok()) RosIo::warn(std::string("could not send the ") + what + ": " + status.toString());
}

void Adapter::drainResults(double now) {
  while (auto m = session_->next(std::chrono::milliseconds(0))) {
    if (m->has_error()) {
      RosIo::warn("server: " + m->error().field() + ": " + m->error().message());
      if (m->sequence() == outstanding_) outstanding_ = 0;
      continue;
    }
    if (!m->has_cycle()) continue;
    if (m->sequence() >= outstanding_) outstanding_ = 0;
    const Trajectory t = api::fromMessage(m->cycle().selected());
    if (t.empty()) continue;  // no path: the staleness limit stops the robot if this goes on
    last_result_ = now;
    stale_published_ = false;
    if (estop_) continue;  // engaged: the empty path it published stands
    publishTrajectory(t, outstanding_since_);
    tracker_.follow(t);
  }
}

void Adapter::run() {
  const double period = 1.0 / config_.control_rate_hz;
  double next_state = 0.0, next_plan = 0.0;
  std::thread connector([this] { connectLoop(); });
  while (RosIo::ok()) {
    const double now = RosIo::now();
    {
      std::lock_guard lock(mutex_);
      if (sessionUsable()) {
        // Maps first, then state and goal, then the cycle: the server applies them in order. The
        // windows are pasted into the regional map, which covers the robot and the goal.
        if (goal_ && state_ && grid_) {
          try {
            if (region_.cover({state_->pose.position(), Vec2{goal_->x, goal_->y}}, *grid_))
              region_sent_ = false;
            std::vector<MapPatch> changed;
            if (pending_window_) {
              if (auto p = region_.paste(*pending_window_)) changed.push_back(std::move(*p));
              pending_window_.reset();
            }
            for (const auto& u : pending_updates_) {
              if (auto p = region_.pastePatch(*grid_, u)) changed.push_back(std::move(*p));
            }
            pending_updates_.clear();
            if (pending_elevation_) {
              if (auto p = region_.pasteElevation(pending_elevation_->first, pending_elevation_->second))
                changed.push_back(std::move(*p));
              pending_elevation_.reset();
            }
            if (!region_sent_) {
              sent(session_->sendMap(*region_.map()), "map");
              region_sent_ = true;
            } else {
              for (const auto& p : changed) sent(session_->sendPatch(p), "patch");
            }
          } catch (const Error& e) {
            RosIo::warn(std::string("cost map not used: ") + e.what());
          }
        }
        if (state_ && now >= next_state) {
          sent(session_->sendState(*state_), "state");
          next_state = now + 1.0 / config_.state_rate_hz;
        }
        if (goal_ && goal_dirty_) {
          sent(session_->sendGoal(*goal_, goal_id_), "goal");
          goal_dirty_ = false;
        }
        const bool waiting = outstanding_ != 0 && now - outstanding_since_ < config_.staleness_s;
        if (goal_ && state_ && grid_ && now >= next_plan && !waiting) {
          client::CycleOptions o;
          o.deadline_ms = config_.cycle_deadline_ms;
          sent(session_->sendState(*state_), "state");
          outstanding_ = session_->requestCycle(o);
          outstanding_since_ = now;
          next_plan = now + 1.0 / config_.planning_rate_hz;
        }
        drainResults(now);
      }
      // Safe when things go wrong: no fresh trajectory -> an empty path and, tracking, a stop.
      const bool stale = last_result_ == 0.0 || now - last_result_ > config_.staleness_s;
      if (stale && last_result_ != 0.0 && !stale_published_) {
        RosIo::warn("no fresh trajectory for " + std::to_string(config_.staleness_s) +
                    " s: publishing an empty path" + (config_.track ? " and stopping" : ""));
        publishTrajectory({}, now);
        tracker_.follow({});
        stale_published_ = true;
      }
      if (config_.track && !estop_ && state_) {
        VelocityCommand v;
        if (!stale) v = tracker_.command(*state_, period);
        ros_->publishTwist(v.v, v.omega);
      }
    }
    RosIo::sleepFor(period);
  }
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  reconnect_.notify_all();
  connector.join();  // a hello in flight gives up within its attempt timeout
}

}  // namespace tseasl::warthog
