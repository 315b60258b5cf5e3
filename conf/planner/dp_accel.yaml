# The light-curtain device is a runtime argument, so that planner and simulator share ONE
# LightCurtainDevice object (no `device:` key here): planner = hydra.utils.instantiate(cfg.planner)(device=device).
# (_partial_: passing the device to instantiate() itself would give the planner a DictConfig copy of it.)
# Exact DP under the velocity AND acceleration limits (beyond the paper). The sensor must set
# max_angular_acceleration_deg_s2 (the paper's galvo: 5.0e7 deg/s^2 -> 0.01125 deg per column^2).
_partial_: true
_target_: lc_active.planning.dp.AccelDPPlanner
n_nodes: 80
r_min: 3.0
r_max: 70.4
spacing: linear
interpolation: nearest
outside_map: 0.0
utility_tol: 1.0e-6
