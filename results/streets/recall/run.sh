#!/usr/bin/env bash
# Where the curtains' AP gain lies on the precision-recall curve (evaluation only, resumable): each model of the
# two-process main job (ddp2_vkitti[_s<seed>]) and of the schedule on two processes (schedule2_vkitti[_s<seed>]), every
# seed done, is evaluated again with its test sweep exported as KITTI label files (exports/, not committed), with DP
# curtains and with the error oracle's; each sweep must equal the one already in results/streets/runs/ (the run's own,
# errors_<run>; checked). benchmarks/recall_steps.py then splits each curtain's gain into precision at recalls already
# reached and recall tenths reached first, per model and as means over the seeds of each family (summary.txt).
cd "$(dirname "$0")/../../.." && export OMP_NUM_THREADS=1 WANDB_MODE=disabled
here=results/streets/recall runs=results/streets/runs
: > $here/summary.part
for family in ddp2_vkitti schedule2_vkitti; do
  for planner in dp oracle_errors; do
    prefix=$([ $planner = dp ] || echo errors_) dirs=()
    for s in 0 1 2 3 4; do
      name=$family$([ $s = 0 ] || echo _s$s) out=$here/exports/$prefix$family$([ $s = 0 ] || echo _s$s)
      same=$runs/$prefix$name
      [ -s $runs/$name/sweep_test.csv ] && [ -s $same/sweep_test.csv ] || continue
      if [ ! -s $out/sweep_test.csv ]; then
        rm -rf $out
        python -m lc_active.evaluate +experiment=synthetic_3curtains relief=vkitti eval_curtains=3 callbacks=default \
          ckpt_path=$PWD/$runs/$name/checkpoints/last.ckpt $([ $planner = dp ] || echo planner=$planner) \
          callbacks.sweep.export_kitti=true \
          hydra.run.dir=$PWD/$out > $out.log 2>&1 || { echo "$out: evaluation failed, see $out.log"; exit 1; }
      fi
      cmp -s $same/sweep_test.csv $out/sweep_test.csv || { echo "$out: the re-evaluation differs from $same"; exit 1; }
      dirs+=($out)
    done
    [ ${#dirs[@]} = 0 ] && continue
    { echo; echo "=== $family, curtains by $planner, ${#dirs[@]} seeds"; python benchmarks/recall_steps.py "${dirs[@]}"; } \
      >> $here/summary.part
  done
done
mv $here/summary.part $here/summary.txt
