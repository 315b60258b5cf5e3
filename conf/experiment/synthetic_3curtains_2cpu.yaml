# @package _global_
# The main job on both cores of a 2-core CPU machine: two one-thread DDP processes (gloo) of one cloud each, so the
# same global batch of 2 as the one-process job (synthetic_3curtains), and twice its steps in 1.3 times its wall-clock
# (its detector runs on one thread, so the second core idles there). Measured over seeds in results/streets.md §14.
defaults:
  - synthetic_3curtains
  - override /trainer: ddp_cpu
task_name: synthetic_3curtains_2cpu
data:
  batch_size: 1
trainer:
  max_steps: 3000
