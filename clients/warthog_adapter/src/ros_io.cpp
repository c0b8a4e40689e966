// Compiled as C++17: see ros_io.hpp.
#include "tseasl/warthog/ros_io.hpp"

#include "tseasl/warthog/ros_messages.hpp"

#include <ros/ros.h>

namespace tseasl::warthog {

struct RosIo::Impl {
  ros::NodeHandle nh;
  ros::AsyncSpinner spinner{2};
  RosCallbacks callbacks;
  ros::Subscriber odom, costmap, updates, goal, estop, elevation;
  ros::Publisher path, trajectory, cmd_vel;
};

RosIo::RosIo(const RosTopics& t, RosCallbacks callbacks) : impl_(std::make_unique<Impl>()) {
  auto& i = *impl_;
  i.callbacks = std::move(callbacks);
  i.odom = i.nh.subscribe<nav_msgs::Odometry>(t.odometry, 10, [this](const nav_msgs::Odometry::ConstPtr& m) {
    impl_->callbacks.odometry(fromRos(*m));
  });
  i.costmap = i.nh.subscribe<nav_msgs::OccupancyGrid>(
      t.costmap, 2,
      [this](const nav_msgs::OccupancyGrid::ConstPtr& m) { impl_->callbacks.costmap(fromRos(*m)); });
  i.updates = i.nh.subscribe<map_msgs::OccupancyGridUpdate>(
      t.costmap_updates, 10, [this](const map_msgs::OccupancyGridUpdate::ConstPtr& m) {
        impl_->callbacks.costmap_update(fromRos(*m));
      });
  i.goal = i.nh.subscribe<geometry_msgs::PoseStamped>(
      t.goal, 2,
      [this](const geometry_msgs::PoseStamped::ConstPtr& m) { impl_->callbacks.goal(fromRos(*m)); });
  i.estop = i.nh.subscribe<std_msgs::Bool>(
      t.estop, 2, [this](const std_msgs::Bool::ConstPtr& m) { impl_->callbacks.estop(m->data); });
  if (!t.elevation.empty()) {
    i.elevation = i.nh.subscribe<sensor_msgs::Image>(
        t.elevation, 2,
        [this](const sensor_msgs::Image::ConstPtr& m) { impl_->callbacks.elevation(fromRos(*m)); });
  }
  i.path = i.nh.advertise<nav_msgs::Path>(t.path, 2, true);
  i.trajectory = i.nh.advertise<trajectory_msgs::MultiDOFJointTrajectory>(t.trajectory, 2, true);
  if (t.publish_cmd_vel) i.cmd_vel = i.nh.advertise<geometry_msgs::Twist>(t.cmd_vel, 2);
  i.spinner.start();
}

RosIo::~RosIo() {
  impl_->spinner.stop();
}

void RosIo::publishTrajectory(const std::vector<PathPoint>& points, const std::string& frame,
                              const std::string& joint, double start_time) {
  const ros::Time start(start_time);
  impl_->path.publish(toPath(points, frame, start));
  impl_->trajectory.publish(toMultiDof(points, frame, joint, start));
}

void RosIo::publishTwist(double v, double omega) {
  geometry_msgs::Twist t;
  t.linear.x = v;
  t.angular.z = omega;
  impl_->cmd_vel.publish(t);
}

double RosIo::now() {
  return ros::Time::now().toSec();
}
bool RosIo::ok() {
  return ros::ok();
}
void RosIo::sleepFor(double seconds) {
  ros::Duration(seconds).sleep();
}
void RosIo::info(const std::string& text) {
  ROS_INFO("%s", text.c_str());
}
void RosIo::warn(const std::string& text) {
  ROS_WARN("%s", text.c_str());
}

void initRos(int& argc, char** argv, const std::string& node_name) {
  ros::init(argc, argv, node_name);
}

}  // namespace tseasl::warthog
