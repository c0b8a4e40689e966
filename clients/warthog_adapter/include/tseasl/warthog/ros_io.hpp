#pragma once
// The adapter's ROS 1 boundary. ROS 1's generated message headers do not compile as C++20 (they
// use std::allocator<void>::rebind), so everything that touches a ROS message lives in
// ros_io.cpp, compiled as C++17, and crosses this header as plain data. This header includes no
// ROS and no tseasl header, so both sides can include it.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace tseasl::warthog {

struct GridData {  ///< nav_msgs/OccupancyGrid
  std::string frame;
  double resolution = 0.0;
  std::uint32_t width = 0, height = 0;
  double origin_x = 0.0, origin_y = 0.0, origin_yaw = 0.0;
  std::vector<std::int8_t> data;  ///< -1 unknown, 0..100
};
struct GridUpdateData {  ///< map_msgs/OccupancyGridUpdate
  std::string frame;
  std::int32_t x = 0, y = 0;
  std::uint32_t width = 0, height = 0;
  std::vector<std::int8_t> data;
};
struct ImageData {  ///< sensor_msgs/Image
  std::string frame;
  std::uint32_t width = 0, height = 0;
  std::string encoding;
  bool bigendian = false;
  std::uint32_t step = 0;  ///< bytes per row
  std::vector<std::uint8_t> data;
};
struct OdometryData {  ///< nav_msgs/Odometry
  std::string frame;
  double x = 0.0, y = 0.0, yaw = 0.0;
  double v = 0.0;  ///< forward speed, child frame
};
struct GoalData {  ///< geometry_msgs/PoseStamped
  std::string frame;
  double x = 0.0, y = 0.0, yaw = 0.0;
};
/// One trajectory point for ROS: the body's heading `yaw` (so a Path's orientations stay the
/// robot's even in reverse), the speed `v` signed (negative reversing) and the yaw rate `omega`
/// (a turn in place: v = 0, omega != 0).
struct PathPoint {
  double x = 0.0, y = 0.0, yaw = 0.0, kappa = 0.0, v = 0.0, t = 0.0, omega = 0.0;
  double roll = 0.0, pitch = 0.0;  ///< the planned attitude on the ground (0 without elevation)
};

struct RosTopics {
  std::string odometry, costmap, costmap_updates, goal, estop, path, trajectory, cmd_vel;
  bool publish_cmd_vel = false;
  std::string elevation;  ///< sensor_msgs/Image 32FC1 aligned with the cost map; empty: none
};

struct RosCallbacks {
  std::function<void(const OdometryData&)> odometry;
  std::function<void(const GridData&)> costmap;
  std::function<void(const GridUpdateData&)> costmap_update;
  std::function<void(const GoalData&)> goal;
  std::function<void(bool)> estop;
  std::function<void(const ImageData&)> elevation;
};

/// ROS node handle, subscriptions (on a two-thread async spinner) and publishers.
class RosIo {
 public:
  RosIo(const RosTopics& topics, RosCallbacks callbacks);
  ~RosIo();
  RosIo(const RosIo&) = delete;
  RosIo& operator=(const RosIo&) = delete;

  /// nav_msgs/Path (stamps = start + t) and trajectory_msgs/MultiDOFJointTrajectory (one
  /// transform and one twist (v, v * kappa) per point), both latched.
  void publishTrajectory(const std::vector<PathPoint>& points, const std::string& frame,
                         const std::string& joint, double start_time);
  void publishTwist(double v, double omega);
  [[nodiscard]] static double now();
  [[nodiscard]] static bool ok();
  static void sleepFor(double seconds);
  static void info(const std::string& text);
  static void warn(const std::string& text);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Starts ROS (takes ROS's own arguments out of argv).
void initRos(int& argc, char** argv, const std::string& node_name);

}  // namespace tseasl::warthog
