# Two-process DDP on CPU (gloo): tests the distributed code paths without GPUs.
defaults:
  - cpu
  - _self_
strategy: ddp
devices: 2
