#!/usr/bin/env bash
# Calibrated visibility utility against entropy on the population-statistics main models (one job at a time).
set -u
cd /work/main && . .venv/bin/activate
export OMP_NUM_THREADS=1 WANDB_MODE=disabled
R=results/claims_v2/runs; O=results/bn_population/visibility; mkdir -p $O
for s in 0 1 2; do
  ck=$R/dp3_s$s/checkpoints/population_bn.ckpt
  python benchmarks/calibration.py --ckpt $ck --frames 50 --write $O/calib_dp3_s$s.json +experiment=synthetic_3curtains > $O/calib_dp3_s$s.txt 2>$O/calib_dp3_s$s.log
  sc=$(python -c "import json;print(json.load(open('$O/calib_dp3_s$s.json'))['scale'])"); bi=$(python -c "import json;print(json.load(open('$O/calib_dp3_s$s.json'))['bias'])")
  python -m lc_active.evaluate +experiment=synthetic_visibility_calibrated calibration.scale=$sc calibration.bias=$bi callbacks=default ckpt_path=$ck eval_curtains=3 hydra.run.dir=$O/eval_visibility_dp3_s$s > $O/eval_visibility_dp3_s$s.log 2>&1
  python benchmarks/curtain_diagnostics.py --ckpt $ck --experiment synthetic_3curtains --frames 200 --planners dp > $O/diag_entropy_dp3_s$s.txt 2>$O/diag_entropy_dp3_s$s.log
  python benchmarks/curtain_diagnostics.py --ckpt $ck --experiment synthetic_visibility_calibrated --frames 200 calibration.scale=$sc calibration.bias=$bi --planners dp > $O/diag_visibility_dp3_s$s.txt 2>$O/diag_visibility_dp3_s$s.log
done
echo VIS_DONE > $O/DONE
