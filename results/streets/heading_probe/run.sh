#!/usr/bin/env bash
# Issue 21, results/streets.md §24: do the detector's features tell a car's heading where its class head does not?
# benchmarks/heading_probe.py on the models whose checkpoints this machine holds (skips done outputs).
cd "$(dirname "$0")/../../.." && export OMP_NUM_THREADS=1 WANDB_MODE=disabled
here=results/streets/heading_probe
probe() {  # probe RUN OUT [OVERRIDE ...] (the overrides before the options: --worlds would take them)
  local run=results/streets/runs/$1 out=$here/$2.txt; shift 2
  [ -s $out ] || [ ! -s $run/sweep_test.csv ] && return
  python benchmarks/heading_probe.py --ckpt $run/checkpoints/last.ckpt "$@" --fit-frames 100 --frames 200 \
    --worlds test factor_parking unseen > $out.part 2> $out.log && mv $out.part $out
}
probe v5_augfull_long_ddp2_vkitti_s3 v5_augfull_long_s3
probe v5_aug4h_long_ddp2_vkitti v5_aug4h_long_s0 model=second_cpu_headings
# the same cars with one ground-truth curtain (planner=oracle) before the features are read: more points on them
probe v5_augfull_long_ddp2_vkitti_s3 v5_augfull_long_s3_oracle1 --curtains 1 --planner oracle
# §24: the RPN twice as wide, and the class head that scores a cell apart from its heading, seeds as they finish
for family in "v5_aug64_long model.rpn_filters=64 model.rpn_upsample_filters=64" "v5_aughead_long model.class_head=heading"; do
  set -- $family; name=$1; shift
  for s in 0 1 2 3 4; do
    probe ${name}_ddp2_vkitti$([ $s = 0 ] || echo _s$s) ${name}_s$s "$@"
  done
done
