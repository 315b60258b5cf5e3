# SECOND exactly as in the paper (docs/original_system.md §6). Units: metres, radians.
# Ego frame: x forward, y left, z up, origin at the camera (z = 0 is camera height).
_target_: lc_active.models.second.SECOND
_convert_: all

# --- voxelisation: grid (nx, ny, nz) = (70.4/0.05, 80/0.05, 4/0.1) = (1408, 1600, 40)
point_cloud_range: [0.0, -40.0, -3.0, 70.4, 40.0, 1.0]   # [x_min, y_min, z_min, x_max, y_max, z_max]
voxel_size: [0.05, 0.05, 0.1]
max_points_per_voxel: 5
max_voxels_train: 17000          # per sample, training and online curtain generation
max_voxels_eval: 40000           # per sample, evaluation
shuffle_points: true
num_point_features: 4            # (x, y, z, intensity); mean-of-points VFE

# --- SpMiddleFHD: [41,1600,1408] -> [2,200,176] x 64 -> BEV 128 ch x 200 x 176 (stride 8, 0.4 m cells)
middle_channels: [16, 32, 64, 64]

# --- RPNV2, one block: conv3x3 + 5 x conv3x3, 128 filters; 1x1 deblock to 128
rpn_filters: 128
rpn_layers: 5
rpn_upsample_filters: 128

# --- anchors: car (w 1.6, l 3.9, h 1.56) written (l, w, h); centre 1 m below the camera; 0 and 90 deg
anchor_size_lwh: [3.9, 1.6, 1.56]
anchor_z_centre: -1.0
anchor_rotations: [0.0, 1.5707963267948966]

# --- targets (axis-aligned BEV IoU of 0/90-snapped boxes) and losses
matched_threshold: 0.6
unmatched_threshold: 0.45
matching: nearest_bev            # SECOND's; "rotated" (rotated BEV IoU) for anchors at other headings (model=second_cpu_headings)
regress_min_points: 0           # SECOND: every positive anchor regresses its box; N > 0: only those on a GT car with >= N input points (results/streets.md)
class_head: anchors              # SECOND: a sigmoid per anchor; "heading": one objectness per cell and a softmax over the anchor headings (results/streets.md §24)
focal_alpha: 0.25
focal_gamma: 2.0
cls_weight: 1.0
smooth_l1_sigma: 3.0
loc_weight: 2.0                  # angle residual encoded as sin(pred - target)
dir_weight: 0.2
num_dir_bins: 2
dir_offset: 0.0
dir_limit_offset: 0.0           # spec: 1; 0 is the value consistent with the [0, pi) -> bin 0 target (see SECOND docstring)

# --- post-processing
score_threshold: 0.3
nms_iou_threshold: 0.01          # rotated BEV IoU
nms_pre_max: 1000
nms_post_max: 100
post_center_range: [0.0, -40.0, -2.2, 70.4, 40.0, 0.8]

# --- beyond the paper: a head that learns where the detector's own detections are wrong (lc_active/error_map.py),
# on detached features; utility=errors gives its map to the planner
error_head: false

# --- optimisation (read by the training module through model.optim_hparams / build_optimizer)
# The schedule's length is the trainer's max_steps (paper: 15775 = "10 VKITTI epochs" at batch 6, set by
# +experiment=vkitti_3curtains); the batch size is data.batch_size; gradient clipping (global norm 10) is
# trainer.gradient_clip_val.
optim:
  lr_max: 2.25e-3                # Adam, one-cycle from lr_max/10, cosine, 40 % warm-up, to lr_max/10/1e4
  div_factor: 10.0
  final_div_factor: 1.0e4
  pct_start: 0.4
  weight_decay: 0.01             # decoupled (AdamW), also on BN parameters
  betas: [0.9, 0.99]             # beta1 follows the one-cycle momentum 0.95 -> 0.85 -> 0.95
  momentum_range: [0.85, 0.95]
