# @package _global_
# Baseline (paper Table 2): trained and evaluated with the random planner and one curtain.
defaults:
  - synthetic_3curtains
  - override /planner: random
task_name: synthetic_random
max_curtains: 1
eval_curtains: 1
