#!/usr/bin/env bash
# Issues 21 and 23 (results/streets.md §21): of the moderate cars an error-oracle curtain reaches, which become
# detections? benchmarks/evidence.py (one curtain of planner=oracle_errors, 200 frames) on the held-out test world and
# on the unseen world, for the v5 model families, then the table (evidence_summary.py). Printouts already there are
# kept; a family's seeds whose training has not finished are skipped.
cd "$(dirname "$0")/../../.." && export OMP_NUM_THREADS=1 WANDB_MODE=disabled
here=results/streets/evidence

evidence() {  # evidence FAMILY SEED WORLD EXPERIMENT
  local run=results/streets/runs/$1$([ $2 = 0 ] || echo _s$2) out=$here/$1_s$2_$3.txt
  [ -s $out ] || [ ! -s $run/sweep_test.csv ] && return
  python benchmarks/evidence.py --ckpt $run/checkpoints/last.ckpt --planner oracle_errors --frames 200 \
    +experiment=$4 relief=vkitti > $out.part 2> $out.log && mv $out.part $out && rm $out.log
}

families="v5_ddp2_vkitti:0,1,2,3,4 v5_aug_ddp2_vkitti:0,1,2,3,4 v5_long_ddp2_vkitti:0,1 v5_aug_long_ddp2_vkitti:0,1,2,3,4 v5_aug_9000_ddp2_vkitti:0"
for spec in $families; do
  for s in $(echo ${spec#*:} | tr , ' '); do
    evidence ${spec%%:*} $s test synthetic_3curtains
    evidence ${spec%%:*} $s unseen synthetic_unseen_world
  done
done
python benchmarks/evidence_summary.py --pattern "$here/{family}_s{seed}_{world}.txt" --family $families > $here/summary.md
