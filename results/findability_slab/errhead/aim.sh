#!/usr/bin/env bash
# Where the first curtain goes on the error head's model, seed 0 (results/streets/runs/errhead_schedule_vkitti), 200 test
# frames: the DP on the entropy against the DP on the head's map (benchmarks/curtain_aim.py); resumable.
cd "$(dirname "$0")/../../.." && export OMP_NUM_THREADS=1 WANDB_MODE=disabled
here=results/findability_slab/errhead
ckpt=results/streets/runs/errhead_schedule_vkitti/checkpoints/last.ckpt
for utility in entropy errors; do
  out=$here/aim_${utility}_s0.txt
  [ -s $out ] || { python benchmarks/curtain_aim.py --ckpt $ckpt --frames 200 model.error_head=true utility=$utility \
    --planners dp > $out.part 2> $out.log && mv $out.part $out; }
done
