#!/usr/bin/env bash
# Box residuals and direction trained only on cars with input points (results/streets/runs/haspoints_vkitti[_s<seed>],
# model.regress_min_points=1) against the main job (results/claims_v3/runs/dp3_s<seed>), Welch's interval between the
# families, on the held-out test world and on the unseen world; retention (unseen / test at 0 curtains) per seed.
# Seeds: the arguments (default 0 1 2 3 4).
cd "$(dirname "$0")/../../.." && here=results/streets/haspoints
seeds=${*:-0 1 2 3 4}
runs=results/streets/runs
python benchmarks/paired_sweeps.py --welch --gain 1 --over 0 --seeds $seeds --a "$runs/haspoints_vkitti_s{seed}" \
  --b 'results/claims_v3/runs/dp3_s{seed}' > $here/test_vs_dp3.txt
python benchmarks/paired_sweeps.py --welch --gain 1 --over 0 --seeds $seeds --a "$runs/unseen_haspoints_vkitti_s{seed}" \
  --b "$runs/unseen_dp3_s{seed}" > $here/unseen_vs_unseen_dp3.txt
python - $seeds > $here/retention.txt <<'PY'
import sys
sys.path.insert(0, "benchmarks")
from claims_stats import read_sweep, t_interval, welch
seeds = [int(s) for s in sys.argv[1:]]
def ap0(folder):
    return read_sweep(f"{folder}/sweep_test.csv")[0]["3d/moderate/iou0.5/R11"]
runs = "results/streets/runs"
ratios = {}
for model, test, unseen in (("haspoints", f"{runs}/haspoints_vkitti_s{{}}", f"{runs}/unseen_haspoints_vkitti_s{{}}"),
                            ("dp3", "results/claims_v3/runs/dp3_s{}", f"{runs}/unseen_dp3_s{{}}")):
    ratios[model] = [100 * ap0(unseen.format(s)) / ap0(test.format(s)) for s in seeds]
    print(f"{model}: unseen / test at 0 curtains (3D AP@0.5 moderate R11), seeds {seeds}: "
          f"{' '.join(f'{r:.0f}' for r in ratios[model])} %, mean {t_interval(ratios[model])} %")
print(f"haspoints - dp3: {welch(ratios['haspoints'], ratios['dp3'])} points (Welch)")
PY
tail -n +1 $here/test_vs_dp3.txt $here/unseen_vs_unseen_dp3.txt $here/retention.txt
