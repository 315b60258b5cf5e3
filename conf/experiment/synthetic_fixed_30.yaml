# @package _global_
# Baseline (paper Table 2): trained and evaluated with the fixed_30 planner and one curtain.
defaults:
  - synthetic_3curtains
  - override /planner: fixed_30
task_name: synthetic_fixed_30
max_curtains: 1
eval_curtains: 1
