#!/usr/bin/env bash
# curtain_memory=true on the five main-job checkpoints of the claims study v3 (evaluation only, 0..10 curtains),
# paired against their own test sweeps (results/claims_v3/runs/dp3_s<seed>/sweep_test.csv) by
#   python benchmarks/paired_sweeps.py --a 'results/findability_slab/memory10_dp3_s{seed}' --b 'results/claims_v3/runs/dp3_s{seed}' --seeds 0 1 2 3 4
# (the first runs, memory_dp3_s<seed>, stopped at 3 curtains: eval_curtains=3)
cd "$(dirname "$0")/../.." && export OMP_NUM_THREADS=1 WANDB_MODE=disabled
for s in 0 1 2 3 4; do
  out=results/findability_slab/memory10_dp3_s$s
  [ -f $out/sweep_test.csv ] && continue
  python -m lc_active.evaluate +experiment=synthetic_3curtains curtain_memory=true callbacks=default \
    ckpt_path=results/claims_v3/runs/dp3_s$s/checkpoints/last.ckpt eval_curtains=10 hydra.run.dir=$out > $out.log 2>&1
done
