# @package _global_
# Ablation: curtains generated offline, i.e. by the frozen initial weights, instead of online.
defaults:
  - synthetic_3curtains
task_name: synthetic_offline
generation: offline
