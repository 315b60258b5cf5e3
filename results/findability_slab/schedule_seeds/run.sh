#!/usr/bin/env bash
# The missed cars over seeds for the ground-truth-to-DP schedule: for each seed with a finished training, three DP
# curtains with curtain memory on results/streets/runs/schedule_vkitti[_s<seed>], 200 test frames
# (benchmarks/curtain_diagnostics.py, evaluation only), as ../mixed_seeds/run.sh does for the constant mixture and the
# main model (whose reports it reads); then the summary over the seeds done (summary.txt). Re-run to add seeds.
cd "$(dirname "$0")/../../.." && export OMP_NUM_THREADS=1 WANDB_MODE=disabled
here=results/findability_slab/schedule_seeds
for s in 0 1 2 3 4; do
  run=results/streets/runs/schedule_vkitti$([ $s = 0 ] || echo _s$s); out=$here/schedule_s$s.txt
  # a training still running already has a last.ckpt (of its first epoch): wait for its test sweep
  [ -s $out ] || [ ! -f $run/sweep_test.csv ] || { python benchmarks/curtain_diagnostics.py --ckpt $run/checkpoints/last.ckpt \
    --frames 200 --curtains 3 curtain_memory=true --planners dp > $out.part 2> $out.log && mv $out.part $out; }
done
python benchmarks/missed_summary.py --compare schedule --models "schedule=$here/schedule_s[0-9].txt" \
  "mixed=results/findability_slab/mixed_seeds/mixed_s[0-9].txt" "dp3=results/findability_slab/mixed_seeds/dp3_s[0-9].txt" \
  > $here/summary.txt
cat $here/summary.txt
