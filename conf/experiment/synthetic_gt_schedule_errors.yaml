# @package _global_
# Beyond the paper: the schedule from ground-truth to DP training curtains (synthetic_gt_schedule), with an error head
# (lc_active/error_map.py): on the detector's detached BEV features it learns, at every training step, the bird's-eye
# footprints of the errors of that step's own detections (missed cars at 3D IoU > 0.7, false positives: the error
# oracle's rule, from ground truth). The detector and its training curtains are those of the schedule; at test,
# utility=errors gives the planner the head's map instead of the entropy (no ground truth is read there).
defaults:
  - synthetic_gt_schedule
task_name: synthetic_gt_schedule_errors
model:
  error_head: true
