# The light-curtain device is a runtime argument, so that planner and simulator share ONE
# LightCurtainDevice object (no `device:` key here): planner = hydra.utils.instantiate(cfg.planner)(device=device).
# (_partial_: passing the device to instantiate() itself would give the planner a DictConfig copy of it.)
# Frontoparallel curtain at a planar depth drawn from U[5, 60] m for every curtain.
_partial_: true
_target_: lc_active.planning.baselines.RandomFrontoparallelPlanner
depth_min_m: 5.0
depth_max_m: 60.0
