# @package _global_
# Beyond the paper: the galvo also has an acceleration limit (5e7 deg/s^2, the authors' value) and the
# curtain is planned by the acceleration-limited DP over pairs of consecutive nodes.
defaults:
  - synthetic_3curtains
  - override /planner: dp_accel
task_name: synthetic_accel
sensor:
  max_angular_acceleration_deg_s2: 5.0e7
