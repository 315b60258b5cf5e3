# The light-curtain device is a runtime argument, so that planner and simulator share ONE
# LightCurtainDevice object (no `device:` key here): planner = hydra.utils.instantiate(cfg.planner)(device=device).
# (_partial_: passing the device to instantiate() itself would give the planner a DictConfig copy of it.)
# Frontoparallel curtain at planar depth 30 m.
_partial_: true
_target_: lc_active.planning.baselines.FixedDepthPlanner
depth_m: 30.0
