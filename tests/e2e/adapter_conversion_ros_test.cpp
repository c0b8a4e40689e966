// The adapter's ROS side (C++17): messages to plain data and trajectories to Path and
// MultiDOFJointTrajectory messages.
#include "tseasl/warthog/ros_messages.hpp"

#include <gtest/gtest.h>

namespace tseasl::warthog {
namespace {

TEST(AdapterRos, OccupancyGridAndItsUpdateBecomePlainData) {
  nav_msgs::OccupancyGrid g;
  g.header.frame_id = "odom";
  g.info.resolution = 0.2F;
  g.info.width = 3;
  g.info.height = 2;
  g.info.origin.position.x = -3.0;
  g.info.origin.position.y = 7.5;
  g.info.origin.orientation = quaternionOf(0.3);
  g.data = {-1, 0, 50, 99, 100, 1};
  const GridData d = fromRos(g);
  EXPECT_EQ(d.frame, "odom");
  EXPECT_EQ(d.width, 3u);
  EXPECT_DOUBLE_EQ(d.origin_x, -3.0);
  EXPECT_DOUBLE_EQ(d.origin_y, 7.5);
  EXPECT_NEAR(d.origin_yaw, 0.3, 1e-12);
  EXPECT_EQ(d.data, g.data);

  map_msgs::OccupancyGridUpdate u;
  u.header.frame_id = "odom";
  u.x = 1;
  u.y = 0;
  u.width = 2;
  u.height = 1;
  u.data = {100, -1};
  const GridUpdateData ud = fromRos(u);
  EXPECT_EQ(ud.x, 1);
  EXPECT_EQ(ud.width, 2u);
  EXPECT_EQ(ud.data, u.data);
}

TEST(AdapterRos, PathStampsAreTheStartPlusTheTrajectorysTimes) {
  // Forward, then back in reverse (the body still facing +x), then a turn in place.
  const std::vector<PathPoint> pts = {{0, 0, 0, 0, 0.0, 0.0, 0.0},
                                      {1, 0, 0, 0.1, 1.0, 1.5, 0.1},
                                      {2, 0.1, 0.2, 0.2, 2.0, 2.25, 0.4},
                                      {1.5, 0.1, 0.2, 0.0, -0.8, 3.5, 0.0},
                                      {1.5, 0.1, 0.9, 0.0, 0.0, 5.0, 0.6}};
  const ros::Time start(1000.0);
  const nav_msgs::Path path = toPath(pts, "odom", start);
  ASSERT_EQ(path.poses.size(), 5u);
  EXPECT_EQ(path.header.frame_id, "odom");
  EXPECT_EQ(path.poses[0].header.stamp, start);
  EXPECT_NEAR((path.poses[2].header.stamp - start).toSec(), 2.25, 1e-9);
  EXPECT_NEAR(yawOf(path.poses[2].pose.orientation), 0.2, 1e-12);

  EXPECT_NEAR(yawOf(path.poses[3].pose.orientation), 0.2, 1e-12) << "the body's heading, also in reverse";

  const auto traj = toMultiDof(pts, "odom", "base_link", start);
  ASSERT_EQ(traj.points.size(), 5u);
  EXPECT_EQ(traj.joint_names, std::vector<std::string>{"base_link"});
  EXPECT_DOUBLE_EQ(traj.points[2].velocities[0].linear.x, 2.0);
  EXPECT_DOUBLE_EQ(traj.points[2].velocities[0].angular.z, 0.4);
  EXPECT_DOUBLE_EQ(traj.points[3].velocities[0].linear.x, -0.8) << "signed in reverse";
  EXPECT_DOUBLE_EQ(traj.points[4].velocities[0].linear.x, 0.0) << "a turn in place";
  EXPECT_DOUBLE_EQ(traj.points[4].velocities[0].angular.z, 0.6);
  EXPECT_NEAR(yawOf(traj.points[4].transforms[0].rotation), 0.9, 1e-12);
  EXPECT_NEAR(traj.points[1].time_from_start.toSec(), 1.5, 1e-9);
  EXPECT_DOUBLE_EQ(traj.points[1].transforms[0].translation.x, 1.0);
}

}  // namespace
}  // namespace tseasl::warthog
