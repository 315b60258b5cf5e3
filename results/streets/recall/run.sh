#!/usr/bin/env bash
# Where one curtain's AP gain lies on the precision-recall curve (evaluation only, resumable): each model of the
# two-process main job (ddp2_vkitti[_s<seed>]) and of the schedule on two processes (schedule2_vkitti[_s<seed>]), every
# seed done, is evaluated again with its test sweep exported as KITTI label files (exports/, not committed; the
# sweep must equal the run's own sweep_test.csv, checked), then benchmarks/recall_steps.py splits each curtain's
# gain into precision at recalls already reached and recall tenths reached first (summary.txt).
cd "$(dirname "$0")/../../.." && export OMP_NUM_THREADS=1 WANDB_MODE=disabled
here=results/streets/recall
dirs=()
for family in ddp2_vkitti schedule2_vkitti; do
  for s in 0 1 2 3 4; do
    name=$family$([ $s = 0 ] || echo _s$s)
    run=results/streets/runs/$name out=$here/exports/$name
    [ -s $run/sweep_test.csv ] || continue
    if [ ! -s $out/sweep_test.csv ]; then
      rm -rf $out
      python -m lc_active.evaluate +experiment=synthetic_3curtains relief=vkitti eval_curtains=3 callbacks=default \
        ckpt_path=$PWD/$run/checkpoints/last.ckpt callbacks.sweep.export_kitti=true hydra.run.dir=$PWD/$out \
        > $here/exports/$name.log 2>&1 || { echo "$name: evaluation failed, see $here/exports/$name.log"; exit 1; }
    fi
    cmp -s $run/sweep_test.csv $out/sweep_test.csv || { echo "$name: the re-evaluation differs from $run"; exit 1; }
    dirs+=($out)
  done
done
python benchmarks/recall_steps.py "${dirs[@]}" > $here/summary.txt
