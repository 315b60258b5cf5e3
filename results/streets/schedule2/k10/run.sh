#!/usr/bin/env bash
# Ten DP curtains on the schedule's two-process models (FAMILY[_s<seed>], default schedule2_vkitti; evaluation only,
# resumable), with curtain memory (memory_s<seed>) and without (plain_s<seed>, the paper's planner): do later curtains
# find the cars the first look missed on a detector that can use a curtain on such a car, and how much of that is
# memory's? Sweeps exported (exports/, not committed) for benchmarks/recall_steps.py (summary.txt); rows 0..3 must equal
# memory_FAMILY[_s<seed>] and FAMILY[_s<seed>] (checked). Then compare.sh with the same arguments.
#   [SEEDS="0 1"] bash results/streets/schedule2/k10/run.sh [FAMILY OUT]   # e.g. v5_schedule2_vkitti results/streets/schedule2/k10_v5
cd "$(dirname "$0")/../../../.." && export OMP_NUM_THREADS=1 WANDB_MODE=disabled
family=${1:-schedule2_vkitti} here=${2:-results/streets/schedule2/k10} runs=results/streets/runs
mkdir -p $here
: > $here/summary.part
for variant in memory plain; do
  dirs=()
  for s in ${SEEDS:-0 1 2 3 4}; do
    name=$family$([ $s = 0 ] || echo _s$s) out=$here/exports/${variant}_s$s
    [ $variant = memory ] && same=$runs/memory_$name extra=curtain_memory=true || same=$runs/$name extra=
    [ -s $runs/$name/sweep_test.csv ] || continue
    if [ ! -s $out/sweep_test.csv ]; then
      rm -rf $out && mkdir -p $here/exports
      python -m lc_active.evaluate +experiment=synthetic_3curtains relief=vkitti eval_curtains=10 callbacks=default \
        ckpt_path=$PWD/$runs/$name/checkpoints/last.ckpt $extra callbacks.sweep.export_kitti=true \
        hydra.run.dir=$PWD/$out > $out.log 2>&1 || { echo "$out: evaluation failed, see $out.log"; exit 1; }
    fi
    cmp -s <(head -5 $same/sweep_test.csv) <(head -5 $out/sweep_test.csv) \
      || { echo "$out: rows 0..3 differ from $same"; exit 1; }
    mkdir -p $here/${variant}_s$s && cp $out/sweep_test.{csv,md,png} $here/${variant}_s$s/
    dirs+=($out)
  done
  { echo; echo "=== ten DP curtains, $variant, ${#dirs[@]} seeds"; python benchmarks/recall_steps.py "${dirs[@]}"; } \
    >> $here/summary.part
done
mv $here/summary.part $here/summary.txt
