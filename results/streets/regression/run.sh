#!/usr/bin/env bash
# Issue 21: why do the main job's models put almost no box on a car at an oblique heading? How much of its box
# residuals each model regresses (benchmarks/box_regression.py), 60 frames of the held-out test world, 0 curtains, and
# what its detections make of the cars with points.
cd "$(dirname "$0")/../../.." && export OMP_NUM_THREADS=1 WANDB_MODE=disabled
here=results/streets/regression

probe() {  # probe CKPT OUT [OVERRIDE ...]: skipped if OUT exists or the run has not finished (no sweep_test.csv)
  local ckpt=$1 out=$2; shift 2
  [ -s $out ] || [ ! -s $(dirname $(dirname $ckpt))/sweep_test.csv ] && return
  python benchmarks/box_regression.py --ckpt $ckpt --experiment synthetic_unseen_factors "data.test_dataset.worlds=[${WORLD:-test}]" \
    "$@" > $out.part 2> $out.log && mv $out.part $out
}

for s in 0 1 2 3 4; do  # the claims study's five main models
  probe results/claims_v3/runs/dp3_s$s/checkpoints/last.ckpt $here/dp3_s$s.txt
done
# three times the budget; trained with ground-truth curtains; per-object rotation (seed 0 of each)
probe results/streets/runs/long_frozen_vkitti/checkpoints/last.ckpt $here/long_frozen_s0.txt
probe results/streets/runs/oracle_trained_vkitti/checkpoints/last.ckpt $here/oracle_trained_s0.txt
probe results/streets/runs/oracle_trained_vkitti/checkpoints/last.ckpt $here/oracle_trained_s0_oracle3.txt --curtains 3 \
  --planner oracle  # with 3 ground-truth curtains
probe results/streets/runs/objects_vkitti/checkpoints/last.ckpt $here/objects_s0.txt
probe results/streets/runs/objects_long_vkitti/checkpoints/last.ckpt $here/objects_long_s0.txt  # and at 4500 steps
for s in 1 2; do
  probe results/streets/runs/objects_long_vkitti_s$s/checkpoints/last.ckpt $here/objects_long_s$s.txt
done
# anchors at four headings, matched by rotated BEV IoU (model=second_cpu_headings)
for s in 0 1 2; do
  probe results/streets/runs/headings4_vkitti$([ $s = 0 ] || echo _s$s)/checkpoints/last.ckpt $here/headings4_s$s.txt \
    model=second_cpu_headings
done
# the 64-beam-only model (mb64_frozen_vkitti), on its own 64-beam clouds
probe results/streets/runs/mb64_frozen_vkitti/checkpoints/last.ckpt $here/mb64_s0.txt lidar=multi_beam lidar.num_beams=64
# box residuals and direction trained only on cars with input points (haspoints_vkitti[_s1..], model.regress_min_points=1)
for s in 0 1 2 3 4; do
  probe results/streets/runs/haspoints_vkitti$([ $s = 0 ] || echo _s$s)/checkpoints/last.ckpt $here/haspoints_s$s.txt \
    model.regress_min_points=1
done
# can the detector represent a heading at all? The main job trained on the first 40 training frames only
# (overfit40_vkitti), probed on those 40 frames (the avenue world's first) and on the test world; the main job's seed 0
# on the same 40 frames for comparison
WORLD=avenue probe results/streets/runs/overfit40_vkitti/checkpoints/last.ckpt $here/overfit40_s0_train40.txt --frames 40
WORLD=avenue probe results/claims_v3/runs/dp3_s0/checkpoints/last.ckpt $here/dp3_s0_train40.txt --frames 40
probe results/streets/runs/overfit40_vkitti/checkpoints/last.ckpt $here/overfit40_s0.txt
# §22: the v5 main job and the augmented 6000-step families (SECOND's global augmentation; its full recipe with
# per-object rotation), on the held-out test world and on the angled-parking world (factor_parking)
for family in v5_ddp2_vkitti v5_aug_long_ddp2_vkitti v5_augfull_long_ddp2_vkitti v5_augany_long_ddp2_vkitti; do
  for s in 0 1 2 3 4; do
    run=results/streets/runs/$family$([ $s = 0 ] || echo _s$s)
    probe $run/checkpoints/last.ckpt $here/${family}_s$s.txt
    WORLD=factor_parking probe $run/checkpoints/last.ckpt $here/${family}_s${s}_factor_parking.txt
  done
done
# §23–24, each family with the overrides its tests name: anchors at four headings with the global augmentation
# (v5_aug4h_long_ddp2_vkitti), the RPN twice as wide (v5_aug64_...), the class head that scores a cell apart from its
# heading (v5_aughead_...); the same two worlds
for family in "v5_aug4h_long_ddp2_vkitti model=second_cpu_headings" \
              "v5_aug64_long_ddp2_vkitti model.rpn_filters=64 model.rpn_upsample_filters=64" \
              "v5_aughead_long_ddp2_vkitti model.class_head=heading"; do
  set -- $family; name=$1; shift
  for s in 0 1 2 3 4; do
    run=results/streets/runs/$name$([ $s = 0 ] || echo _s$s)
    probe $run/checkpoints/last.ckpt $here/${name}_s$s.txt "$@"
    WORLD=factor_parking probe $run/checkpoints/last.ckpt $here/${name}_s${s}_factor_parking.txt "$@"
  done
done
