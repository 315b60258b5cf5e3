#!/usr/bin/env bash
# Ten DP curtains with curtain memory on the schedule's two-process models (schedule2_vkitti[_s<seed>]; evaluation
# only, resumable): do later curtains, sent past what earlier ones sensed, find the cars the first look missed on a
# detector that can use a curtain on such a car? Sweeps exported (exports/, not committed) for
# benchmarks/recall_steps.py (summary.txt); rows 0..3 must equal memory_schedule2_vkitti[_s<seed>] (checked).
cd "$(dirname "$0")/../../../.." && export OMP_NUM_THREADS=1 WANDB_MODE=disabled
here=results/streets/schedule2/k10 runs=results/streets/runs dirs=()
for s in 0 1 2 3 4; do
  name=schedule2_vkitti$([ $s = 0 ] || echo _s$s) out=$here/exports/memory_s$s
  [ -s $runs/$name/sweep_test.csv ] || continue
  if [ ! -s $out/sweep_test.csv ]; then
    rm -rf $out && mkdir -p $here/exports
    python -m lc_active.evaluate +experiment=synthetic_3curtains relief=vkitti eval_curtains=10 callbacks=default \
      ckpt_path=$PWD/$runs/$name/checkpoints/last.ckpt curtain_memory=true callbacks.sweep.export_kitti=true \
      hydra.run.dir=$PWD/$out > $out.log 2>&1 || { echo "$out: evaluation failed, see $out.log"; exit 1; }
  fi
  cmp -s <(head -5 $runs/memory_$name/sweep_test.csv) <(head -5 $out/sweep_test.csv) \
    || { echo "$out: rows 0..3 differ from $runs/memory_$name"; exit 1; }
  mkdir -p $here/memory_s$s && cp $out/sweep_test.{csv,md,png} $here/memory_s$s/
  dirs+=($out)
done
python benchmarks/recall_steps.py "${dirs[@]}" > $here/summary.txt
