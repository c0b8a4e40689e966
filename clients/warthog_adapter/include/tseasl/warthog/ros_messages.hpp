#pragma once
// ROS 1 messages <-> the plain data of ros_io.hpp. C++17 only (ROS 1 message headers); used by
// ros_io.cpp and the conversion tests.

#include "tseasl/warthog/ros_io.hpp"

#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/Twist.h>
#include <map_msgs/OccupancyGridUpdate.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Odometry.h>
#include <nav_msgs/Path.h>
#include <sensor_msgs/Image.h>
#include <std_msgs/Bool.h>
#include <trajectory_msgs/MultiDOFJointTrajectory.h>

#include <cmath>

namespace tseasl::warthog {

inline double yawOf(const geometry_msgs::Quaternion& q) {
  return std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
}
inline geometry_msgs::Quaternion quaternionOf(double yaw) {
  geometry_msgs::Quaternion q;
  q.z = std::sin(yaw / 2.0);
  q.w = std::cos(yaw / 2.0);
  return q;
}

/// The rotation R = Rz(yaw) Ry(pitch) Rx(roll) (REP 103).
inline geometry_msgs::Quaternion quaternionOf(double roll, double pitch, double yaw) {
  const double cr = std::cos(roll / 2.0), sr = std::sin(roll / 2.0);
  const double cp = std::cos(pitch / 2.0), sp = std::sin(pitch / 2.0);
  const double cy = std::cos(yaw / 2.0), sy = std::sin(yaw / 2.0);
  geometry_msgs::Quaternion q;
  q.w = cr * cp * cy + sr * sp * sy;
  q.x = sr * cp * cy - cr * sp * sy;
  q.y = cr * sp * cy + sr * cp * sy;
  q.z = cr * cp * sy - sr * sp * cy;
  return q;
}

inline ImageData fromRos(const sensor_msgs::Image& m) {
  ImageData d;
  d.frame = m.header.frame_id;
  d.width = m.width;
  d.height = m.height;
  d.encoding = m.encoding;
  d.bigendian = m.is_bigendian != 0;
  d.step = m.step;
  d.data = m.data;
  return d;
}

inline GridData fromRos(const nav_msgs::OccupancyGrid& g) {
  GridData d;
  d.frame = g.header.frame_id;
  d.resolution = g.info.resolution;
  d.width = g.info.width;
  d.height = g.info.height;
  d.origin_x = g.info.origin.position.x;
  d.origin_y = g.info.origin.position.y;
  d.origin_yaw = yawOf(g.info.origin.orientation);
  d.data = g.data;
  return d;
}
inline GridUpdateData fromRos(const map_msgs::OccupancyGridUpdate& u) {
  GridUpdateData d;
  d.frame = u.header.frame_id;
  d.x = u.x;
  d.y = u.y;
  d.width = u.width;
  d.height = u.height;
  d.data = u.data;
  return d;
}
inline OdometryData fromRos(const nav_msgs::Odometry& o) {
  return {o.header.frame_id, o.pose.pose.position.x, o.pose.pose.position.y, yawOf(o.pose.pose.orientation),
          o.twist.twist.linear.x};
}
inline GoalData fromRos(const geometry_msgs::PoseStamped& p) {
  return {p.header.frame_id, p.pose.position.x, p.pose.position.y, yawOf(p.pose.orientation)};
}

inline nav_msgs::Path toPath(const std::vector<PathPoint>& points, const std::string& frame,
                             const ros::Time& start) {
  nav_msgs::Path path;
  path.header.frame_id = frame;
  path.header.stamp = start;
  for (const auto& p : points) {
    geometry_msgs::PoseStamped ps;
    ps.header.frame_id = frame;
    ps.header.stamp = start + ros::Duration(p.t);
    ps.pose.position.x = p.x;
    ps.pose.position.y = p.y;
    ps.pose.orientation = quaternionOf(p.roll, p.pitch, p.yaw);
    path.poses.push_back(ps);
  }
  return path;
}

inline trajectory_msgs::MultiDOFJointTrajectory toMultiDof(const std::vector<PathPoint>& points,
                                                           const std::string& frame, const std::string& joint,
                                                           const ros::Time& start) {
  trajectory_msgs::MultiDOFJointTrajectory out;
  out.header.frame_id = frame;
  out.header.stamp = start;
  out.joint_names = {joint};
  for (const auto& p : points) {
    trajectory_msgs::MultiDOFJointTrajectoryPoint q;
    geometry_msgs::Transform tf;
    tf.translation.x = p.x;
    tf.translation.y = p.y;
    tf.rotation = quaternionOf(p.yaw);
    q.transforms.push_back(tf);
    geometry_msgs::Twist tw;
    tw.linear.x = p.v;       // signed: negative in reverse
    tw.angular.z = p.omega;  // also the rate of a turn in place, where v = 0
    q.velocities.push_back(tw);
    q.time_from_start = ros::Duration(p.t);
    out.points.push_back(q);
  }
  return out;
}

}  // namespace tseasl::warthog
