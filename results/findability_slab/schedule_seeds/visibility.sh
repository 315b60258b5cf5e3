#!/usr/bin/env bash
# The visibility-aware utility on calibrated probabilities, re-judged on the schedule models (issue 23, item 5), as the
# claims study did on the main models (results/claims_v3/runs/calib_dp3_s<seed>, eval_dp3_s<seed>_visibility): per
# finished seed, Platt scaling fitted on 50 validation frames (benchmarks/calibration.py), then 3 curtains of
# +experiment=synthetic_visibility_calibrated on the test world; then the comparisons (visibility_vs_dp.txt paired on
# the same models, visibility_vs_visibility_dp3.txt Welch against the main models).
cd "$(dirname "$0")/../../.." && export OMP_NUM_THREADS=1 WANDB_MODE=disabled
here=results/findability_slab/schedule_seeds runs=results/streets/runs done=()
for s in 0 1 2 3 4; do
  run=$runs/schedule_vkitti$([ $s = 0 ] || echo _s$s); ckpt=$run/checkpoints/last.ckpt
  [ -f $run/sweep_test.csv ] || continue
  fit=$here/calib_s$s.calibration.json out=$runs/visibility_schedule_vkitti_s$s
  [ -s $fit ] || python benchmarks/calibration.py --ckpt $ckpt --frames 50 --write $fit +experiment=synthetic_3curtains \
    > $here/calib_s$s.txt 2> $here/calib_s$s.log
  read scale bias < <(python -c "import json; f = json.load(open('$fit')); print(f['scale'], f['bias'])")
  [ -f $out/sweep_test.csv ] || python -m lc_active.evaluate +experiment=synthetic_visibility_calibrated \
    calibration.scale=$scale calibration.bias=$bias callbacks=default ckpt_path=$ckpt eval_curtains=3 \
    hydra.run.dir=$out > $out.log 2>&1
  done+=($s)
done
[ ${#done[@]} -gt 0 ] || exit 0
python benchmarks/paired_sweeps.py --gain 1 --over 0 --seeds ${done[@]} --a "$runs/visibility_schedule_vkitti_s{seed}" \
  --b "$runs/dp_schedule_vkitti_s{seed}" > $here/visibility_vs_dp.txt
python benchmarks/paired_sweeps.py --welch --gain 1 --over 0 --seeds ${done[@]} --a "$runs/visibility_schedule_vkitti_s{seed}" \
  --b 'results/claims_v3/runs/eval_dp3_s{seed}_visibility' > $here/visibility_vs_visibility_dp3.txt
cat $here/visibility_vs_dp.txt $here/visibility_vs_visibility_dp3.txt
