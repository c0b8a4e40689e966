#pragma once
// The Warthog adapter: a ROS 1 node on the robot that streams its local cost map, odometry and
// goals to the planning server and publishes each selected trajectory (nav_msgs/Path and
// trajectory_msgs/MultiDOFJointTrajectory), optionally tracking it itself on cmd_vel.

#include "tseasl/client/client.hpp"
#include "tseasl/core/pure_pursuit.hpp"
#include "tseasl/warthog/grid_conversion.hpp"
#include "tseasl/warthog/ros_io.hpp"

#include <condition_variable>
#include <filesystem>
#include <mutex>
#include <optional>
#include <string>

namespace tseasl::warthog {

struct AdapterConfig {
  std::string server = "127.0.0.1:50051";
  /// TLS and authentication: keys tls, tls_ca, tls_cert, tls_key, tls_server_name, token_file.
  client::ChannelOptions channel;
  std::string robot_id = "warthog";
  std::string profile = "default";
  // Topics.
  std::string odometry_topic = "/odometry/filtered";
  std::string costmap_topic = "/move_base/local_costmap/costmap";
  std::string costmap_updates_topic = "/move_base/local_costmap/costmap_updates";
  std::string goal_topic = "/move_base_simple/goal";
  std::string estop_topic = "/estop";  ///< std_msgs/Bool, true = engaged
  std::string path_topic = "/tseasl/path";
  std::string trajectory_topic = "/tseasl/trajectory";
  std::string cmd_vel_topic = "/cmd_vel";
  /// sensor_msgs/Image (32FC1, metres, NaN unknown) of the ground under the local cost map, cell
  /// for cell (the same width, height and row order); empty: the cost map alone (2D planning).
  std::string elevation_topic;
  // Frames: odometry, cost map and goals must all be in `odom_frame`.
  std::string odom_frame = "odom";
  std::string base_frame = "base_link";
  // Rates and limits.
  double state_rate_hz = 10.0;
  double planning_rate_hz = 1.0;
  double control_rate_hz = 20.0;
  double cycle_deadline_ms = 800.0;
  double staleness_s = 3.0;  ///< no fresh trajectory for this long: publish an empty path, stop
  double reconnect_initial_s = 0.5;
  double reconnect_max_s = 8.0;
  bool track = false;  ///< publish cmd_vel from pure pursuit on the selected trajectory
  /// What the robot's local planner (or, tracking, the adapter) follows, declared in the hello:
  /// a Warthog reverses and turns in place; set them false for a local planner that cannot.
  MotionFilter motions{true, true};
  RobotModel robot = RobotModel::warthog();
};

/// Reads a config file (every key optional; unknown keys are errors naming them).
[[nodiscard]] AdapterConfig loadAdapterConfig(const std::filesystem::path& file);

class Adapter {
 public:
  explicit Adapter(AdapterConfig config);
  /// Runs until ROS shuts down.
  void run();

 private:
  void onOdometry(const OdometryData& msg);
  void onCostmap(const GridData& msg);
  void onCostmapUpdate(const GridUpdateData& msg);
  void onGoal(const GoalData& msg);
  void onEstop(bool engaged);
  void onElevation(const ImageData& msg);

  /// The connector thread: opens the session, and resumes it (Session::resume with the
  /// reconnect backoff) whenever its stream ends, off the control loop's lock, so that the loop
  /// keeps publishing (staleness, e-stop, cmd_vel) while the server is away.
  void connectLoop();
  /// True when the session is connected; false (and the connector woken) when its stream ended.
  bool sessionUsable();
  void drainResults(double now);
  /// A send that failed means the stream ended: say so; the control loop reconnects.
  static void sent(const client::CallStatus& status, const char* what);
  void publishTrajectory(const Trajectory& t, double start);

  AdapterConfig config_;
  client::Client client_;
  std::unique_ptr<RosIo> ros_;

  std::mutex mutex_;                   // guards everything below (ROS callbacks run on the spinner's threads)
  std::condition_variable reconnect_;  ///< wakes the connector
  /// The session; the control loop uses it only while `connected_`, the connector only while not.
  std::unique_ptr<client::Session> session_;
  bool connected_ = false;
  bool stopping_ = false;
  std::optional<RobotState> state_;
  std::optional<GridInfo> grid_;
  std::optional<Pose2> goal_;
  std::uint64_t goal_id_ = 0;
  bool goal_dirty_ = false;
  bool estop_ = false;
  std::optional<CostMap> pending_window_;  ///< the latest local grid, not yet pasted
  std::vector<MapPatch> pending_updates_;  ///< updates of grid_, not yet pasted
  /// The latest elevation of the window grid_ (the image that came with it), not yet pasted.
  std::optional<std::pair<GridInfo, std::vector<float>>> pending_elevation_;
  RegionalMap region_;
  bool region_sent_ = false;

  PurePursuit tracker_;
  double last_result_ = 0.0;  ///< ROS time of the last fresh trajectory (0: none yet)
  bool stale_published_ = false;
  std::uint64_t outstanding_ = 0;  ///< sequence of the cycle request awaiting its answer
  double outstanding_since_ = 0.0;
};

}  // namespace tseasl::warthog
