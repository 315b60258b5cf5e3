# @package _global_
# Baseline (paper Table 2): trained and evaluated with the greedy_minvel planner and one curtain.
defaults:
  - synthetic_3curtains
  - override /planner: greedy_minvel
task_name: synthetic_greedy_minvel
max_curtains: 1
eval_curtains: 1
