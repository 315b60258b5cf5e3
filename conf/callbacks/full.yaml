# default + the noise-robustness sweep, the timing study and bird's-eye figures.
defaults:
  - default
noise_sweep:
  _target_: lc_active.callbacks.sweep.CurtainSweep
  num_curtains: ${eval_curtains}
  name: noise10
  noise: paper10
  stages: [test]
figures:
  _target_: lc_active.callbacks.figures.BevFigures
  num_scenes: 3
  num_curtains: 3
