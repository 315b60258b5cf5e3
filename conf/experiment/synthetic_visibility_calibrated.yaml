# @package _global_
# Beyond the paper: the visibility-aware utility on Platt-calibrated probabilities (lc_active.calibration). The
# focal-loss detector keeps every background anchor near p = 0.015 (entropy >= 0.07 bits), so the prior's floor
# H(p0) = 0.0077 bits of synthetic_visibility never binds; here the planner's map is the entropy of
# sigmoid(scale * logit + bias) instead (detections, scores and AP are the detector's own).
# Fitted for the shipped model synthetic_3curtains (population BatchNorm statistics) on the 50 val frames (0..3 DP
# curtains each, 3.67 M anchors in view, 2140 positive; mean BCE 0.0173 -> 0.0020 nats) by
#   python benchmarks/calibration.py --ckpt synthetic_3curtains --frames 100 +experiment=synthetic_3curtains
# (output: results/bn_population/calibration_val.txt; the earlier shipped model's fit, scale 2.2283 and bias
# 0.3761: results/visibility/calibration_val.txt). Another detector needs its own fit.
defaults:
  - synthetic_visibility
task_name: synthetic_visibility_calibrated
calibration:
  scale: 2.6781
  bias: 1.7003
