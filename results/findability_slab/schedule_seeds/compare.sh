#!/usr/bin/env bash
# The schedule from ground-truth to DP training curtains (results/streets/runs/schedule_vkitti[_s<seed>]) against the
# main job (results/claims_v3/runs/dp3_s<seed>) and the constant mixture (results/streets/runs/mixfrozen_vkitti[_s<seed>]),
# Welch's interval between families; the error oracle against DP on the same models, paired. Seeds: the arguments
# (default 0 1 2 3 4; every one needs its evaluations, benchmarks/streets.py runs --only ...).
cd "$(dirname "$0")/../../.." && here=results/findability_slab/schedule_seeds
seeds=${*:-0 1 2 3 4}
runs=results/streets/runs
s0() { echo "$1_s{seed}"; }  # the seed-0 runs carry no suffix; results/streets/runs/<name>_s0 links to them
python benchmarks/paired_sweeps.py --welch --gain 1 --over 0 --seeds $seeds --a $(s0 $runs/dp_schedule_vkitti) \
  --b 'results/claims_v3/runs/dp3_s{seed}' > $here/dp_vs_dp3.txt
python benchmarks/paired_sweeps.py --welch --seeds $seeds --a $(s0 $runs/dp_schedule_vkitti) \
  --b $(s0 $runs/dp_mixfrozen_vkitti) > $here/dp_vs_mixed.txt
python benchmarks/paired_sweeps.py --welch --seeds $seeds --a $(s0 $runs/memory_schedule_vkitti) \
  --b 'results/findability_slab/memory_dp3_s{seed}' > $here/memory_vs_memory_dp3.txt
python benchmarks/paired_sweeps.py --welch --seeds $seeds --a $(s0 $runs/unseen_memory_schedule_vkitti) \
  --b $(s0 $runs/unseen_dp3) > $here/unseen_memory_vs_unseen_dp3.txt
python benchmarks/paired_sweeps.py --welch --seeds $seeds --a $(s0 $runs/unseen_memory_schedule_vkitti) \
  --b $(s0 $runs/unseen_memory_mixfrozen_vkitti) > $here/unseen_memory_vs_unseen_memory_mixed.txt
python benchmarks/paired_sweeps.py --gain 1 --over 0 --seeds $seeds --a $(s0 $runs/errors_schedule_vkitti) \
  --b $(s0 $runs/dp_schedule_vkitti) > $here/errors_vs_dp.txt
python - $seeds > $here/targets.txt <<'PY'
import sys
sys.path.insert(0, "benchmarks")
from claims_stats import oracle_fraction, paired, seed_values, t_interval, welch
seeds = [int(s) for s in sys.argv[1:]]
runs, sb_only = "results/streets/runs", "results/claims_v3/runs/sb_only_s{seed}"
for metric in ("3d/moderate/iou0.5/R11", "3d/moderate/iou0.5/R40"):
    sb = seed_values(sb_only, range(5), 0, metric)
    print(f"{metric}, schedule seeds {seeds}; mean [95 % t-interval]")
    print(f"  single-beam-only at 0 curtains (claims_v3 sb_only, 5 seeds): {t_interval(sb)}")
    print(f"  schedule after 1 DP curtain - single-beam-only at 0 (Welch): {welch(seed_values(runs + '/dp_schedule_vkitti_s{seed}', seeds, 1, metric), sb)}")
    for k in (1, 3):
        dp, err = (paired(seed_values(f"{runs}/{m}_s{{seed}}", seeds, k, metric), seed_values(f"{runs}/{m}_s{{seed}}", seeds, 0, metric))
                   for m in ("dp_schedule_vkitti", "errors_schedule_vkitti"))
        print(f"  after {k}: DP gain {dp}, error-oracle gain {err}, DP's share {100 * oracle_fraction(dp.mean, err.mean):.0f} %")
PY
tail -n +1 $here/targets.txt $here/dp_vs_dp3.txt $here/dp_vs_mixed.txt $here/memory_vs_memory_dp3.txt $here/unseen_memory_vs_unseen_dp3.txt $here/unseen_memory_vs_unseen_memory_mixed.txt $here/errors_vs_dp.txt
