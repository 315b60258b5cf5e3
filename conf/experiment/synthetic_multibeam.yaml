# @package _global_
# An N-beam LiDAR (default 16; set lidar.num_beams) as the initial sensor, with 3 curtains.
# Use max_curtains=0 for the LiDAR-only comparison.
defaults:
  - synthetic_3curtains
  - override /lidar: multi_beam
task_name: synthetic_multibeam
