#!/usr/bin/env bash
# Where the first curtain goes and which cars the ground-truth curtain's gain comes from, on the five schedule models
# (results/streets/runs/schedule_vkitti[_s<seed>]), 200 test frames, evaluation only; resumable (a finished file is kept):
#   aim_s<seed>.txt          benchmarks/curtain_aim.py: the cars whose footprint the first curtain crosses, that return
#   oracle_<cars>_s<seed>.txt benchmarks/curtain_diagnostics.py --curtains 1 --planners oracle --oracle-cars <cars>:
#                            ground-truth curtains aimed at every car, only the cars the single beam saw, only those it missed
cd "$(dirname "$0")/../../.." && export OMP_NUM_THREADS=1 WANDB_MODE=disabled
here=results/findability_slab/aim
for s in 0 1 2 3 4; do
  ckpt=results/streets/runs/schedule_vkitti$([ $s = 0 ] || echo _s$s)/checkpoints/last.ckpt
  for cars in all seen missed; do
    out=$here/oracle_${cars}_s$s.txt
    [ -s $out ] || { python benchmarks/curtain_diagnostics.py --ckpt $ckpt --frames 200 --curtains 1 --planners oracle \
      --oracle-cars $cars > $out.part 2> $out.log && mv $out.part $out; }
  done
  out=$here/aim_s$s.txt
  [ -s $out ] || { python benchmarks/curtain_aim.py --ckpt $ckpt --frames 200 --planners dp oracle oracle_errors random \
    > $out.part 2> $out.log && mv $out.part $out; }
done
# the planner's map as the car probabilities (utility=probability; its AP: results/streets/runs/probability_schedule_vkitti*,
# probability_vs_dp.txt): where its first curtain goes, seed 0
out=$here/aim_probability_s0.txt
[ -s $out ] || { python benchmarks/curtain_aim.py --ckpt results/streets/runs/schedule_vkitti/checkpoints/last.ckpt --frames 200 \
  utility=probability --planners dp > $out.part 2> $out.log && mv $out.part $out; }
# the DP's and the error oracle's first curtain, split the same way (all / seen / missed cars)
for s in 0 1 2 3 4; do
  ckpt=results/streets/runs/schedule_vkitti$([ $s = 0 ] || echo _s$s)/checkpoints/last.ckpt
  for planner in dp oracle_errors; do
    out=$here/${planner}_s$s.txt
    [ -s $out ] || { python benchmarks/curtain_diagnostics.py --ckpt $ckpt --frames 200 --curtains 1 --planners $planner \
      > $out.part 2> $out.log && mv $out.part $out; }
  done
done
