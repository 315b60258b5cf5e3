# @package _global_
# Baseline (paper Table 2): trained and evaluated with the fixed_45 planner and one curtain.
defaults:
  - synthetic_3curtains
  - override /planner: fixed_45
task_name: synthetic_fixed_45
max_curtains: 1
eval_curtains: 1
