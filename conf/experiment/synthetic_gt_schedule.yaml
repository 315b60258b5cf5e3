# @package _global_
# Beyond the paper: the main job with a schedule from ground-truth to DP training curtains. The share of training
# samples whose curtains are placed from ground truth (planner=oracle) falls linearly from 1 at the first step to 0 at
# the last (lc_active/callbacks/oracle_schedule.py); the others get the paper's DP curtains on the detector's entropy.
# Tested with DP curtains (the final share is 0). Measured over 5 seeds in results/findability.md.
defaults:
  - synthetic_3curtains
  - override /planner: oracle
task_name: synthetic_gt_schedule
planner:
  oracle_fraction: 1.0
oracle_final_fraction: 0.0
