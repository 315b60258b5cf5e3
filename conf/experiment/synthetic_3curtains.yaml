# @package _global_
# The paper's method at CPU scale on the built-in synthetic streets (the README's main job):
# single-beam LiDAR + up to 3 DP curtains during training (k ~ U{0..3}, online), AP after 0..10 curtains.
defaults:
  - override /data: synthetic
  - override /sensor: vkitti_half
  - override /model: second_cpu
  - override /planner: dp
task_name: synthetic_3curtains
max_curtains: 3
eval_curtains: 10
