# The Virtual KITTI device simulated at half resolution (621x188 px, 621 rays): the CPU-scale default.
# Same field of view, laser and galvo; one simulated column stands for two real ones (3e-5 s).
defaults:
  - vkitti
  - _self_
resolution_scale: 0.5
