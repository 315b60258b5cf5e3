# The light-curtain device is a runtime argument: hydra.utils.instantiate(cfg.planner, device=device),
# so that planner and simulator share ONE LightCurtainDevice object (no `device:` key here).
# Frontoparallel curtain at the depth row of maximal FOV-masked summed uncertainty, at least 5 m.
_target_: lc_active.planning.baselines.FrontoparallelUncertaintyPlanner
min_depth_m: 5.0
