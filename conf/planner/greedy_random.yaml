# The light-curtain device is a runtime argument, so that planner and simulator share ONE
# LightCurtainDevice object (no `device:` key here): planner = hydra.utils.instantiate(cfg.planner)(device=device).
# (_partial_: passing the device to instantiate() itself would give the planner a DictConfig copy of it.)
# Greedy walk over the constraint graph, ties broken by: random.
_partial_: true
_target_: lc_active.planning.baselines.GreedyPlanner
ties: random
n_nodes: 80
r_min: 3.0
r_max: 70.4
spacing: linear
interpolation: nearest
outside_map: 0.0
utility_tol: 1.0e-6
