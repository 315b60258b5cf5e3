# @package _global_
# The paper's noise study: train and evaluate with our "10 %" curtain-noise preset (sensors/noise.py).
defaults:
  - synthetic_3curtains
task_name: synthetic_noise10
noise: paper10
