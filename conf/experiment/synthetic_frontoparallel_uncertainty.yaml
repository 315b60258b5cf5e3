# @package _global_
# Baseline (paper Table 2): trained and evaluated with the frontoparallel_uncertainty planner and one curtain.
defaults:
  - synthetic_3curtains
  - override /planner: frontoparallel_uncertainty
task_name: synthetic_frontoparallel_uncertainty
max_curtains: 1
eval_curtains: 1
