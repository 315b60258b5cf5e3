data:
  _target_: lc_active.data.datamodule.SceneDataModule
  batch_size: 2
  num_workers: 2
  train_dataset:
    _target_: lc_active.data.vkitti.VKittiDataset
    _partial_: true
    root: ${paths.data_dir}/synthetic_v5/${relief.name}
    worlds:
    - avenue
    - oldtown
    - suburb
    - arterial
    variations:
    - clone
    scale: ${..prepare.generator.scale}
    ground_up_axis: z
  val_dataset:
    _target_: lc_active.data.vkitti.VKittiDataset
    _partial_: true
    root: ${..train_dataset.root}
    worlds:
    - avenue_val
    - oldtown_val
    - suburb_val
    - arterial_val
    variations:
    - clone
    scale: ${..prepare.generator.scale}
    ground_up_axis: ${..train_dataset.ground_up_axis}
  test_dataset:
    _target_: lc_active.data.vkitti.VKittiDataset
    _partial_: true
    root: ${..train_dataset.root}
    worlds:
    - factor_parking
    variations:
    - clone
    scale: ${..prepare.generator.scale}
    ground_up_axis: ${..train_dataset.ground_up_axis}
  prepare:
    _target_: lc_active.data.synthetic.ensure_synthetic_dataset
    _partial_: true
    _convert_: all
    root: ${..train_dataset.root}
    relief: ${relief.generator}
    read:
    - ${...train_dataset.worlds}
    - ${...val_dataset.worlds}
    - ${...test_dataset.worlds}
    workers: 2
    splits:
      avenue:
        frames: 400
        seed: 0
      oldtown:
        frames: 400
        seed: 3
        generator:
          street_angle_deg: 0.88
          road_half_width:
          - 2.8
          - 4.0
          sidewalk_width:
          - 1.5
          - 3.0
          parked_per_side:
          - 4
          - 9
          parked_gap:
          - 0.4
          - 3.0
          moving_cars:
          - 0
          - 3
          angled_parking_prob: 0.05
          median_prob: 0.0
          building_prob: 0.9
          van_fraction: 0.054
          truck_fraction: 0.013
      suburb:
        frames: 400
        seed: 4
        generator:
          street_angle_deg: 1.82
          road_half_width:
          - 3.5
          - 5.0
          sidewalk_width:
          - 3.0
          - 5.0
          parked_per_side:
          - 0
          - 4
          parked_gap:
          - 3.0
          - 15.0
          moving_cars:
          - 1
          - 3
          crossing_prob: 0.3
          angled_parking_prob: 0.3
          median_prob: 0.0
          trees:
          - 4
          - 12
          building_prob: 0.4
          wall_prob: 0.6
          van_fraction: 0.067
          truck_fraction: 0.02
      arterial:
        frames: 400
        seed: 5
        generator:
          street_angle_deg: 0.46
          road_half_width:
          - 5.5
          - 8.0
          parked_per_side:
          - 0
          - 3
          parked_gap:
          - 2.0
          - 10.0
          moving_cars:
          - 3
          - 8
          crossing_prob: 0.5
          angled_parking_prob: 0.0
          median_prob: 0.5
          van_fraction: 0.135
          truck_fraction: 0.067
      avenue_val:
        frames: 12
        seed: 10
      oldtown_val:
        frames: 12
        seed: 13
        generator: ${..oldtown.generator}
      suburb_val:
        frames: 12
        seed: 14
        generator: ${..suburb.generator}
      arterial_val:
        frames: 12
        seed: 15
        generator: ${..arterial.generator}
      test:
        frames: 200
        seed: 2
        generator:
          street_angle_deg: 6.78
          road_half_width:
          - 5.0
          - 8.0
          moving_cars:
          - 2
          - 7
          angled_parking_prob: 0.3
          median_prob: 0.6
          van_fraction: 0.121
      unseen:
        frames: 200
        seed: 6
        generator:
          street_angle_law: uniform
          street_angle_deg: 25.0
          road_half_width:
          - 8.5
          - 11.0
          moving_cars:
          - 8
          - 12
          parked_heading_jitter_deg: 12.0
          moving_heading_jitter_deg: 25.0
          crossing_prob: 0.9
          angled_parking_prob: 0.7
          median_prob: 0.0
          van_fraction: 0.3
          truck_fraction: 0.15
      factor_angle:
        frames: 200
        seed: 2
        generator:
          street_angle_law: uniform
          street_angle_deg: 25.0
          road_half_width:
          - 5.0
          - 8.0
          moving_cars:
          - 2
          - 7
          angled_parking_prob: 0.3
          median_prob: 0.6
          van_fraction: 0.121
      factor_width:
        frames: 200
        seed: 2
        generator:
          street_angle_deg: 6.78
          road_half_width:
          - 8.5
          - 11.0
          moving_cars:
          - 2
          - 7
          angled_parking_prob: 0.3
          median_prob: 0.6
          van_fraction: 0.121
      factor_traffic:
        frames: 200
        seed: 2
        generator:
          street_angle_deg: 6.78
          road_half_width:
          - 5.0
          - 8.0
          moving_cars:
          - 8
          - 12
          crossing_prob: 0.9
          angled_parking_prob: 0.3
          median_prob: 0.6
          van_fraction: 0.121
      factor_headings:
        frames: 200
        seed: 2
        generator:
          street_angle_deg: 6.78
          road_half_width:
          - 5.0
          - 8.0
          moving_cars:
          - 2
          - 7
          parked_heading_jitter_deg: 12.0
          moving_heading_jitter_deg: 25.0
          angled_parking_prob: 0.3
          median_prob: 0.6
          van_fraction: 0.121
      factor_parking:
        frames: 200
        seed: 2
        generator:
          street_angle_deg: 6.78
          road_half_width:
          - 5.0
          - 8.0
          moving_cars:
          - 2
          - 7
          angled_parking_prob: 0.7
          median_prob: 0.6
          van_fraction: 0.121
      factor_median:
        frames: 200
        seed: 2
        generator:
          street_angle_deg: 6.78
          road_half_width:
          - 5.0
          - 8.0
          moving_cars:
          - 2
          - 7
          angled_parking_prob: 0.3
          median_prob: 0.0
          van_fraction: 0.121
      factor_vehicles:
        frames: 200
        seed: 2
        generator:
          street_angle_deg: 6.78
          road_half_width:
          - 5.0
          - 8.0
          moving_cars:
          - 2
          - 7
          angled_parking_prob: 0.3
          median_prob: 0.6
          van_fraction: 0.3
          truck_fraction: 0.15
      factor_all:
        frames: 200
        seed: 2
        generator: ${data.prepare.splits.unseen.generator}
    generator:
      scale: 0.5
      camera_height: 1.65
      street_angle_law: laplace
      street_angle_deg: 1.11
      road_half_width:
      - 3.5
      - 6.5
      sidewalk_width:
      - 2.0
      - 4.0
      max_forward: 70.4
      parked_per_side:
      - 2
      - 6
      parked_gap:
      - 0.8
      - 9.0
      moving_cars:
      - 1
      - 5
      crossing_prob: 0.35
      angled_parking_prob: 0.15
      median_prob: 0.25
      median_height:
      - 1.4
      - 1.6
      parked_heading_jitter_deg: 1.0
      moving_heading_jitter_deg: 1.0
      van_fraction: 0.081
      truck_fraction: 0.034
      car_length:
      - 3.15
      - 4.62
      car_width:
      - 1.45
      - 1.81
      car_height:
      - 1.29
      - 1.76
      van_length:
      - 4.4
      - 5.6
      van_width:
      - 1.8
      - 2.1
      van_height:
      - 1.9
      - 2.5
      truck_length:
      - 8.64
      - 11.64
      truck_width:
      - 2.44
      - 2.74
      truck_height:
      - 2.8
      - 3.6
      pedestrians:
      - 0
      - 6
      poles:
      - 2
      - 8
      trees:
      - 0
      - 8
      building_prob: 0.7
      wall_prob: 0.4
      occlusion_thresholds:
      - 0.8
      - 0.4
      truncation_thresholds:
      - 0.15
      - 0.5
      dontcare_min_pixels: 20
      dontcare_max_truncation: 0.75
relief:
  name: vkitti
  generator:
    pitch_offset_deg: 0.55
    pitch_std_deg: 0.59
    roll_offset_deg: 0.45
    roll_std_deg: 1.89
sensor:
  _target_: lc_active.sensors.device.make_device
  camera:
    _target_: lc_active.geometry.camera.PinholeCamera.make
    width: 1242
    height: 375
    hfov_deg: 81.16352842604304
  resolution_scale: 0.5
  laser_x: 3.0
  laser_z: 0.0
  laser_fov_deg: 80.0
  max_angular_velocity_deg_s: 14000.0
  column_time_s: 1.5e-05
  max_angular_acceleration_deg_s2: null
  sheet_thickness_m: 0.00055
  divergence_deg: 0.11
  vertical_extent_m: 3.0
lidar:
  _target_: lc_active.sensors.lidar.single_beam_lidar
  origin_y_m: 0.3
  azimuth_resolution_deg: 0.4
  max_range_m: 80.0
curtain:
  intensity_threshold: 0.19607843137254902
  max_height_m: 2.0
  return_position: curtain
  enforce_limits: true
  hit_model: original
model:
  _target_: lc_active.models.second.SECOND
  _convert_: all
  point_cloud_range:
  - 0.0
  - -40.0
  - -3.0
  - 70.4
  - 40.0
  - 1.0
  voxel_size:
  - 0.08
  - 0.08
  - 0.1
  max_points_per_voxel: 5
  max_voxels_train: 17000
  max_voxels_eval: 40000
  shuffle_points: true
  num_point_features: 4
  middle_channels:
  - 8
  - 16
  - 32
  - 32
  rpn_filters: 32
  rpn_layers: 2
  rpn_upsample_filters: 32
  anchor_size_lwh:
  - 3.9
  - 1.6
  - 1.56
  anchor_z_centre: -1.0
  anchor_rotations:
  - 0.0
  - 1.5707963267948966
  matched_threshold: 0.6
  unmatched_threshold: 0.45
  matching: nearest_bev
  regress_min_points: 0
  class_head: heading
  focal_alpha: 0.25
  focal_gamma: 2.0
  cls_weight: 1.0
  smooth_l1_sigma: 3.0
  loc_weight: 2.0
  dir_weight: 0.2
  num_dir_bins: 2
  dir_offset: 0.0
  dir_limit_offset: 0.0
  score_threshold: 0.3
  nms_iou_threshold: 0.01
  nms_pre_max: 1000
  nms_post_max: 100
  post_center_range:
  - 0.0
  - -40.0
  - -2.2
  - 70.4
  - 40.0
  - 0.8
  error_head: false
  optim:
    lr_max: 0.00225
    div_factor: 10.0
    final_div_factor: 10000.0
    pct_start: 0.4
    weight_decay: 0.01
    betas:
    - 0.9
    - 0.99
    momentum_range:
    - 0.85
    - 0.95
planner:
  _partial_: true
  _target_: lc_active.planning.dp.DPPlanner
  n_nodes: 80
  r_min: 3.0
  r_max: 70.4
  spacing: linear
  interpolation: nearest
  outside_map: 0.0
  utility_tol: 1.0e-06
trainer:
  _target_: lightning.pytorch.Trainer
  default_root_dir: ${paths.output_dir}
  accelerator: cpu
  devices: 1
  max_steps: 1500
  max_epochs: -1
  check_val_every_n_epoch: 1
  limit_val_batches: 1.0
  gradient_clip_val: 10.0
  log_every_n_steps: 10
  num_sanity_val_steps: 0
  deterministic: false
  enable_progress_bar: true
  fast_dev_run: false
logger:
  csv:
    _target_: lightning.pytorch.loggers.CSVLogger
    save_dir: ${paths.output_dir}
    name: csv
callbacks:
  val_sweep:
    _target_: lc_active.callbacks.sweep.CurtainSweep
    num_curtains: ${max_curtains}
    name: sweep
    noise: ${noise}
    stages:
    - validate
    export_kitti: false
    planner: ${planner_name}
  sweep:
    _target_: lc_active.callbacks.sweep.CurtainSweep
    num_curtains: ${eval_curtains}
    name: sweep
    noise: ${noise}
    stages:
    - test
    planner: ${planner_name}
    export_kitti: false
  population_bn:
    _target_: lc_active.callbacks.population_bn.PopulationBatchNorm
    statistics: ${bn_statistics}
    frames: 400
    batch: 16
    freeze_at: 0.4
  oracle_schedule:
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
paths:
  output_dir: ${hydra:runtime.output_dir}
  data_dir: ${oc.env:DATADIR,data}
task_name: synthetic_3curtains
planner_name: ${hydra:runtime.choices.planner}
seed: 0
threads: 1
max_curtains: 3
generation: online
noise: null
eval_curtains: 1
uncertainty_reduce: mean
utility: entropy
prior_occupancy: null
beam_visibility: column
curtain_memory: false
occlusion: false
object_height_m:
- 1.38
- 1.75
calibration: null
return_feature: intensity
bn_statistics: frozen
oracle_final_fraction: null
test: true
ckpt_path: /work/main/results/streets/runs/v5_aughead_long_ddp2_vkitti_s1/checkpoints/last.ckpt
