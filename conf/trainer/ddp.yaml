# Multi-GPU data parallel on one node (all visible GPUs). Each rank generates its own curtains.
defaults:
  - cpu
  - _self_
accelerator: gpu
devices: -1
strategy: ddp
sync_batchnorm: true
