// A fake Clearpath Warthog for the adapter's end-to-end test (C++17: ROS 1 messages). It reads a
// raw-mode map_server world (PGM of OccupancyGrid values, origin at 0, 0), publishes odometry at
// 50 Hz in `odom` and a 30 m rolling-window local cost map of what is around it at 1 Hz (plus an
// update message between grids), sends the goal, engages an e-stop for a while when asked, and
// integrates cmd_vel as a unicycle within the Warthog's limits (a command older than 0.5 s stops
// it, as twist_mux does). It checks every Path and MultiDOFJointTrajectory it receives and prints
// one line per event on stdout for the test to read:
//   odom <t> <x> <y> <yaw> <v>       path <t> <points> <ok 0|1> <why>       traj <t> <points> <ok> <why>
//   cmd <t> <v> <w>                  estop <t> <0|1>                          goal_reached <t>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/Twist.h>
#include <map_msgs/OccupancyGridUpdate.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Odometry.h>
#include <nav_msgs/Path.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <std_msgs/Bool.h>
#include <trajectory_msgs/MultiDOFJointTrajectory.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <mutex>
#include <sstream>
#include <string>
#include <vector>

namespace {

struct World {
  int width = 0, height = 0;
  double resolution = 0.2;
  std::vector<int> occ;  // row 0 = lowest row; -1 unknown
  int at(int i, int j) const {
    if (i < 0 || j < 0 || i >= width || j >= height) return -1;
    return occ[static_cast<std::size_t>(j * width + i)];
  }
};

World loadRaw(const std::string& pgm, double resolution) {
  std::ifstream in(pgm, std::ios::binary);
  std::string magic;
  int w = 0, h = 0, maxv = 0;
  in >> magic >> w >> h >> maxv;
  in.get();
  World world;
  world.width = w;
  world.height = h;
  world.resolution = resolution;
  world.occ.resize(static_cast<std::size_t>(w * h));
  std::vector<unsigned char> row(static_cast<std::size_t>(w));
  for (int r = 0; r < h; ++r) {
    in.read(reinterpret_cast<char*>(row.data()), w);
    for (int i = 0; i < w; ++i) {
      const int v = row[static_cast<std::size_t>(i)];
      world.occ[static_cast<std::size_t>((h - 1 - r) * w + i)] = v == 255 ? -1 : v;
    }
  }
  return world;
}

double arg(int argc, char** argv, const std::string& name, double fallback) {
  for (int i = 1; i + 1 < argc; ++i)
    if (argv[i] == name) return std::stod(argv[i + 1]);
  return fallback;
}
std::string sarg(int argc, char** argv, const std::string& name) {
  for (int i = 1; i + 1 < argc; ++i)
    if (argv[i] == name) return argv[i + 1];
  return {};
}

geometry_msgs::Quaternion quat(double yaw) {
  geometry_msgs::Quaternion q;
  q.z = std::sin(yaw / 2);
  q.w = std::cos(yaw / 2);
  return q;
}

std::mutex out_mutex;
void emit(const std::string& line) {
  std::lock_guard<std::mutex> lock(out_mutex);
  std::printf("%s\n", line.c_str());
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "fake_warthog");
  const World world = loadRaw(sarg(argc, argv, "--world"), arg(argc, argv, "--resolution", 0.2));
  double x = arg(argc, argv, "--x", 4.0), y = arg(argc, argv, "--y", 20.0), v = 0.0, w = 0.0;
  const double gx = arg(argc, argv, "--goal-x", 36.0), gy = arg(argc, argv, "--goal-y", 20.0);
  const double estop_at = arg(argc, argv, "--estop-at", -1.0),
               estop_for = arg(argc, argv, "--estop-for", 0.0);
  const double max_speed = 2.0, max_reverse = 1.0, max_accel = 1.0, max_decel = 2.0, max_yaw_rate = 4.0;
  double yaw0 = arg(argc, argv, "--yaw", 0.0);

  double yaw = yaw0;
  ros::NodeHandle nh;
  auto odom_pub = nh.advertise<nav_msgs::Odometry>("/odometry/filtered", 10);
  auto map_pub = nh.advertise<nav_msgs::OccupancyGrid>("/move_base/local_costmap/costmap", 2);
  auto upd_pub = nh.advertise<map_msgs::OccupancyGridUpdate>("/move_base/local_costmap/costmap_updates", 2);
  auto goal_pub = nh.advertise<geometry_msgs::PoseStamped>("/move_base_simple/goal", 1, true);
  auto estop_pub = nh.advertise<std_msgs::Bool>("/estop", 1, true);
  // --slope DEG: the ground rises towards +x at this grade; its elevation goes out with every
  // grid, as a 32FC1 image cell for cell.
  const double slope = std::tan(arg(argc, argv, "--slope", 0.0) * M_PI / 180.0);
  auto elevation_pub = nh.advertise<sensor_msgs::Image>("/elevation", 2);

  std::mutex mutex;
  double cmd_v = 0.0, cmd_w = 0.0, cmd_stamp = -1.0;
  const ros::Time t0 = ros::Time::now();
  const auto since = [&t0] { return (ros::Time::now() - t0).toSec(); };
  auto cmd_sub =
      nh.subscribe<geometry_msgs::Twist>("/cmd_vel", 10, [&](const geometry_msgs::Twist::ConstPtr& m) {
        std::lock_guard<std::mutex> lock(mutex);
        cmd_v = m->linear.x;
        cmd_w = m->angular.z;
        cmd_stamp = since();
      });
  auto path_sub = nh.subscribe<nav_msgs::Path>("/tseasl/path", 10, [&](const nav_msgs::Path::ConstPtr& m) {
    std::string why;
    if (m->header.frame_id != "odom") why = "frame_" + m->header.frame_id;
    for (std::size_t k = 0; k < m->poses.size(); ++k) {
      if (m->poses[k].header.frame_id != "odom") why = "pose_frame";
      if (k > 0 && m->poses[k].header.stamp < m->poses[k - 1].header.stamp) why = "stamps_decrease";
    }
    if (!m->poses.empty() && m->poses.front().header.stamp != m->header.stamp) why = "first_stamp";
    // The planned attitude rides in the orientations: the largest pitch (degrees) along the path.
    double pitch = 0.0;
    for (const auto& ps : m->poses) {
      const auto& q = ps.pose.orientation;
      const double sp = std::clamp(2.0 * (q.w * q.y - q.z * q.x), -1.0, 1.0);
      pitch = std::max(pitch, std::abs(std::asin(sp)) * 180.0 / M_PI);
    }
    std::ostringstream s;
    s << "path " << since() << " " << m->poses.size() << " " << (why.empty() ? 1 : 0) << " "
      << (why.empty() ? "-" : why) << " " << pitch;
    emit(s.str());
  });
  auto traj_sub = nh.subscribe<trajectory_msgs::MultiDOFJointTrajectory>(
      "/tseasl/trajectory", 10, [&](const trajectory_msgs::MultiDOFJointTrajectory::ConstPtr& m) {
        std::string why;
        if (m->header.frame_id != "odom") why = "frame";
        double vmax = 0.0, vmin = 0.0, spin = 0.0;  // spin: the fastest yaw rate at rest (a turn in place)
        for (const auto& p : m->points) {
          if (p.velocities.size() != 1 || p.transforms.size() != 1) {
            why = "shape";
          } else {
            vmax = std::max(vmax, p.velocities[0].linear.x);
            vmin = std::min(vmin, p.velocities[0].linear.x);
            if (p.velocities[0].linear.x == 0.0) spin = std::max(spin, std::abs(p.velocities[0].angular.z));
          }
        }
        if (vmax > max_speed + 1e-6 || vmin < -max_reverse - 1e-6) why = "too_fast";
        std::ostringstream s;
        s << "traj " << since() << " " << m->points.size() << " " << (why.empty() ? 1 : 0) << " "
          << (why.empty() ? "-" : why) << " " << vmax << " " << vmin << " " << spin;
        emit(s.str());
      });
  ros::AsyncSpinner spinner(2);
  spinner.start();

  ros::Duration(1.0).sleep();  // let the adapter subscribe
  geometry_msgs::PoseStamped goal;
  goal.header.frame_id = "odom";
  goal.header.stamp = ros::Time::now();
  goal.pose.position.x = gx;
  goal.pose.position.y = gy;
  goal.pose.orientation = quat(0.0);
  goal_pub.publish(goal);
  std_msgs::Bool estop;
  estop.data = false;
  estop_pub.publish(estop);

  const double dt = 0.02;
  ros::Rate rate(1.0 / dt);
  int tick = 0;
  bool reached = false, estop_on = false;
  nav_msgs::OccupancyGrid grid;
  while (ros::ok()) {
    const double t = since();
    if (estop_at >= 0.0) {
      const bool want = t >= estop_at && t < estop_at + estop_for;
      if (want != estop_on) {
        estop_on = want;
        estop.data = want;
        estop_pub.publish(estop);
        emit("estop " + std::to_string(t) + " " + (want ? "1" : "0"));
      }
    }
    double cv = 0.0, cw = 0.0;
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (cmd_stamp >= 0.0 && t - cmd_stamp < 0.5) {
        cv = cmd_v;
        cw = cmd_w;
      }
    }
    // The unicycle within the Warthog's limits: speeding up at max_accel, slowing at max_decel,
    // either way.
    const double target = std::clamp(cv, -max_reverse, max_speed);
    const bool faster = std::abs(target) > std::abs(v) && target * v >= 0.0;
    const double step = (faster ? max_accel : max_decel) * dt;
    v = std::clamp(target, v - step, v + step);
    w = std::clamp(cw, -max_yaw_rate, max_yaw_rate);
    yaw = std::remainder(yaw + w * dt, 2 * M_PI);
    x += v * std::cos(yaw) * dt;
    y += v * std::sin(yaw) * dt;

    nav_msgs::Odometry odom;
    odom.header.frame_id = "odom";
    odom.header.stamp = ros::Time::now();
    odom.child_frame_id = "base_link";
    odom.pose.pose.position.x = x;
    odom.pose.pose.position.y = y;
    odom.pose.pose.orientation = quat(yaw);
    odom.twist.twist.linear.x = v;
    odom.twist.twist.angular.z = w;
    odom_pub.publish(odom);
    if (tick % 25 == 0) {
      std::ostringstream s;
      s << "odom " << t << " " << x << " " << y << " " << yaw << " " << v;
      emit(s.str());
    }
    if (tick % 50 == 0) {
      // The rolling window: 30 m x 30 m around the robot, snapped to whole cells.
      const int n = static_cast<int>(30.0 / world.resolution);
      const int i0 = static_cast<int>(std::floor(x / world.resolution)) - n / 2;
      const int j0 = static_cast<int>(std::floor(y / world.resolution)) - n / 2;
      grid.header.frame_id = "odom";
      grid.header.stamp = ros::Time::now();
      grid.info.resolution = static_cast<float>(world.resolution);
      grid.info.width = static_cast<std::uint32_t>(n);
      grid.info.height = static_cast<std::uint32_t>(n);
      grid.info.origin.position.x = i0 * world.resolution;
      grid.info.origin.position.y = j0 * world.resolution;
      grid.info.origin.orientation = quat(0.0);
      grid.data.assign(static_cast<std::size_t>(n * n), 0);
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i)
          grid.data[static_cast<std::size_t>(j * n + i)] = static_cast<std::int8_t>(world.at(i0 + i, j0 + j));
      map_pub.publish(grid);
      if (slope > 0.0) {
        sensor_msgs::Image img;
        img.header = grid.header;
        img.width = grid.info.width;
        img.height = grid.info.height;
        img.encoding = "32FC1";
        img.is_bigendian = 0;
        img.step = img.width * 4;
        img.data.resize(static_cast<std::size_t>(img.step) * img.height);
        for (int j = 0; j < n; ++j) {
          for (int i = 0; i < n; ++i) {
            const float z = static_cast<float>(slope * (i0 + i + 0.5) * world.resolution);
            std::memcpy(img.data.data() + (static_cast<std::size_t>(j) * n + i) * 4, &z, 4);
          }
        }
        elevation_pub.publish(img);
      }
    } else if (tick % 50 == 25 && grid.info.width > 0) {
      // An update of the grid's lowest rows (unchanged values: exercises the patch path).
      map_msgs::OccupancyGridUpdate u;
      u.header = grid.header;
      u.x = 0;
      u.y = 0;
      u.width = grid.info.width;
      u.height = 5;
      u.data.assign(grid.data.begin(), grid.data.begin() + static_cast<long>(u.width * u.height));
      upd_pub.publish(u);
    }
    if (!reached && std::hypot(x - gx, y - gy) < 2.0) {
      reached = true;
      emit("goal_reached " + std::to_string(t));
    }
    ++tick;
    rate.sleep();
  }
  return 0;
}
