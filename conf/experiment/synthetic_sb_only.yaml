# @package _global_
# Ablation: a detector trained on the single-beam LiDAR alone (K = 0); evaluated with DP curtains 0..10.
defaults:
  - synthetic_3curtains
task_name: synthetic_sb_only
max_curtains: 0
