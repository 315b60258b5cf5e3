# AP after 0..3 curtains on the val set at every validation, after 0..eval_curtains on the test set;
# BatchNorm population statistics (bn_statistics: frozen after the warm-up, or set at the end of fit); checkpoints;
# LR monitor.
val_sweep:
  _target_: lc_active.callbacks.sweep.CurtainSweep
  num_curtains: ${max_curtains}
  name: sweep
  noise: ${noise}
  stages: [validate]
  export_kitti: false
  planner: ${planner_name}  # for titles
sweep:
  _target_: lc_active.callbacks.sweep.CurtainSweep
  num_curtains: ${eval_curtains}
  name: sweep
  noise: ${noise}
  stages: [test]
  planner: ${planner_name}
  export_kitti: false  # true: also write <output_dir>/sweep_test_kitti/{gt,k0,k1,...}/000000.txt ... (KITTI label files)
population_bn:  # bn_statistics=frozen: population statistics after freeze_at of the steps, kept; =population: at the end of fit, into last.ckpt
  _target_: lc_active.callbacks.population_bn.PopulationBatchNorm
  statistics: ${bn_statistics}
  frames: 400
  batch: 16
  freeze_at: 0.4  # bn_statistics=frozen: taken and frozen after this share of the steps (the one-cycle warm-up)
oracle_schedule:  # oracle_final_fraction set: the ground-truth share of training curtains falls linearly from planner.oracle_fraction to it
  _target_: lc_active.callbacks.oracle_schedule.OracleFractionSchedule
  final_fraction: ${oracle_final_fraction}
checkpoint:
  _target_: lightning.pytorch.callbacks.ModelCheckpoint
  dirpath: ${paths.output_dir}/checkpoints
  save_last: true
  every_n_train_steps: 250
lr_monitor:
  _target_: lightning.pytorch.callbacks.LearningRateMonitor
  logging_interval: step
