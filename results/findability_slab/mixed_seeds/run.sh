#!/usr/bin/env bash
# The missed cars over seeds: for each seed with a checkpoint, three DP curtains with curtain memory on the GT-mixed
# model (results/streets/runs/mixfrozen_vkitti[_s<seed>]) and on the claims study's main model
# (results/claims_v3/runs/dp3_s<seed>), 200 test frames (benchmarks/curtain_diagnostics.py, evaluation only);
# then the summary over the seeds done (summary.txt). Re-run to add seeds.
cd "$(dirname "$0")/../../.." && export OMP_NUM_THREADS=1 WANDB_MODE=disabled
here=results/findability_slab/mixed_seeds
for s in 0 1 2 3 4; do
  mixed=results/streets/runs/mixfrozen_vkitti$([ $s = 0 ] || echo _s$s)/checkpoints/last.ckpt
  for pair in "mixed:$mixed" "dp3:results/claims_v3/runs/dp3_s$s/checkpoints/last.ckpt"; do
    name=${pair%%:*}; ckpt=${pair#*:}; out=$here/${name}_s$s.txt
    # a training still running already has a last.ckpt (of its first epoch): wait for its test sweep
    [ -s $out ] || [ ! -f $(dirname $(dirname $ckpt))/sweep_test.csv ] || { python benchmarks/curtain_diagnostics.py --ckpt $ckpt --frames 200 --curtains 3 \
      curtain_memory=true --planners dp > $out.part 2> $out.log && mv $out.part $out; }
  done
done
python benchmarks/missed_summary.py --compare mixed --models "dp3=$here/dp3_s[0-9].txt" "mixed=$here/mixed_s[0-9].txt" \
  > $here/summary.txt
cat $here/summary.txt
