# @package _global_
# The paper's SYNTHIA-AL experiment: 640x480 device, paper SECOND, one GPU, same step count as VKITTI.
defaults:
  - override /data: synthia
  - override /sensor: synthia
  - override /model: second
  - override /planner: dp
  - override /trainer: gpu
task_name: synthia_3curtains
max_curtains: 3
eval_curtains: 10
data:
  batch_size: 6
trainer:
  max_steps: 15775
  val_check_interval: 1000   # steps (the paper evaluated every 1000 steps)
  check_val_every_n_epoch: null
