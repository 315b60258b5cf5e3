# @package _global_
# Baseline (paper Table 2): trained and evaluated with the greedy_random planner and one curtain.
defaults:
  - synthetic_3curtains
  - override /planner: greedy_random
task_name: synthetic_greedy_random
max_curtains: 1
eval_curtains: 1
