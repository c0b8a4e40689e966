# tseasl-warthog-adapter on a Clearpath Warthog (ROS 1). Every key is optional; these are the
# defaults.
server: "127.0.0.1:50051"     # the tseasl-server (host:port)
robot_id: warthog             # one session per robot id
profile: default              # a profile of the server's config

odometry_topic: /odometry/filtered                          # nav_msgs/Odometry, 50 Hz
costmap_topic: /move_base/local_costmap/costmap             # nav_msgs/OccupancyGrid (rolling window)
costmap_updates_topic: /move_base/local_costmap/costmap_updates   # map_msgs/OccupancyGridUpdate
goal_topic: /move_base_simple/goal                          # geometry_msgs/PoseStamped (RViz)
estop_topic: /estop                                         # std_msgs/Bool, true = engaged
path_topic: /tseasl/path                                    # nav_msgs/Path for the local planner
trajectory_topic: /tseasl/trajectory                        # trajectory_msgs/MultiDOFJointTrajectory
cmd_vel_topic: /cmd_vel                                     # geometry_msgs/Twist (track: true only)

odom_frame: odom              # odometry, cost map and goals must be in this frame
base_frame: base_link         # the joint name of the MultiDOF trajectory

state_rate_hz: 10             # states streamed to the server
planning_rate_hz: 1           # planning cycles requested
control_rate_hz: 20           # loop rate (tracking commands)
cycle_deadline_ms: 800        # planning budget per cycle
staleness_s: 3.0              # no fresh trajectory for this long: empty path (and zero twist)
reconnect_initial_s: 0.5      # reconnect backoff, doubling up to
reconnect_max_s: 8.0

track: false                  # true: follow the trajectory with pure pursuit on cmd_vel
reverse: true                 # the local planner follows reverse stretches (signed speeds)
turn_in_place: true           # and turns in place (v = 0, omega != 0); false: plans without them
max_speed: 2.0                # m/s, tracking limits (the Warthog's hard limits are higher)
max_accel: 1.0
max_decel: 2.0
max_lateral_accel: 1.0
max_yaw_rate: 4.0
min_turning_radius: 2.0
max_yaw_accel: 1.0            # rad/s^2, turns in place
reverse_max_speed: 1.0        # m/s
