# The light-curtain device is a runtime argument, so that planner and simulator share ONE
# LightCurtainDevice object (no `device:` key here): planner = hydra.utils.instantiate(cfg.planner)(device=device).
# (_partial_: passing the device to instantiate() itself would give the planner a DictConfig copy of it.)
# Exact velocity-limited DP with the hierarchical smoothness tie-break (paper §4.4 + appendix).
_partial_: true
_target_: lc_active.planning.dp.DPPlanner
n_nodes: 80          # paper: 80 nodes per camera ray
r_min: 3.0           # m
r_max: 70.4          # m, the detector's max depth (node spacing 0.853 m)
spacing: linear      # linear | inverse (uniform in 1/range)
interpolation: nearest  # nearest (paper) | bilinear
outside_map: 0.0     # utility of nodes outside the map (nodes outside the laser FOV are always -inf)
utility_tol: 1.0e-6  # node utilities rounded to 1e-6 x the map's max |utility|; equal sums are ties
