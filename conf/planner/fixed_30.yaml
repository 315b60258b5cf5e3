# The light-curtain device is a runtime argument: hydra.utils.instantiate(cfg.planner, device=device),
# so that planner and simulator share ONE LightCurtainDevice object (no `device:` key here).
# Frontoparallel curtain at planar depth 30 m.
_target_: lc_active.planning.baselines.FixedDepthPlanner
depth_m: 30.0
