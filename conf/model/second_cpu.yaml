# CPU-scale SECOND: the paper preset (second.yaml) with only what must shrink for a 2-core CPU.
# Measured here (benchmarks/detector.py, 1 torch thread on the shared 2-core machine): a training step
# (forward + loss + backward) on a batch of 4 clouds of ~3k single-beam + curtain points takes ~0.5 s
# (~0.25 s for batch 2); the paper preset takes ~2.2 s per *sample*.
defaults:
  - second
  - _self_

# Range: 40 m forward x +-20 m lateral instead of 70.4 x +-40 m. The dense RPN costs ~H*W*F^2; this alone
# shrinks the BEV map from 200 x 176 to 100 x 100 cells (3.5x). Voxel size stays 0.05/0.1 m, so the
# grid is (800, 800, 40), the sparse shape [41, 800, 800] and anchors keep the paper's 0.4 m spacing
# (fine enough to match 1.6 x 3.9 m cars at IoU 0.6). Cars beyond 40 m / 20 m are out of range.
point_cloud_range: [0.0, -20.0, -3.0, 40.0, 20.0, 1.0]
post_center_range: [0.0, -20.0, -2.2, 40.0, 20.0, 0.8]

# Width: half the sparse channels (BEV map 32 ch x 2 z = 64 channels instead of 128) ...
middle_channels: [8, 16, 32, 32]
# ... and a 32-filter RPN with 2 extra conv layers instead of 128 filters x 5: per cell the dense convs
# cost 64*32*9 + 2*32*32*9 = 37k MACs instead of 6*128*128*9 = 885k (24x fewer, on a 3.5x smaller map).
# 64 filters made the batch-4 step ~0.7 s, 32 brings it to ~0.5 s; a single class needs little width.
rpn_filters: 32
rpn_layers: 2
rpn_upsample_filters: 32
