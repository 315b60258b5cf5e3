#!/usr/bin/env bash
# "DP beats every baseline" on the schedule from ground-truth training curtains (issue 23): the DP-trained schedule
# models (results/streets/runs/schedule_vkitti[_s<seed>], 5 seeds) against each baseline trained on the same schedule
# towards its own curtains and tested with them (schedule_<baseline>_vkitti[_s<seed>], the seeds done), after 0 / 1 / 3
# curtains, 3D AP@0.5 moderate, mean [95 % t-interval], Welch's interval of the difference; and the gain of one curtain
# over none within each model, DP's against the baseline's (Welch; the models' own spread cancels) (compare.txt).
cd "$(dirname "$0")/../../.." && here=results/findability_slab/schedule_baselines
python - > $here/compare.txt <<'PY'
import sys
from pathlib import Path
sys.path.insert(0, "benchmarks")
from claims_plan import BASELINES
from claims_stats import read_sweep, t_interval, welch
runs = Path("results/streets/runs")
def family(name):
    folders = [runs / (name + (f"_s{s}" if s else "")) for s in range(5)]
    return [read_sweep(f / "sweep_test.csv") for f in folders if (f / "sweep_test.csv").is_file()]
dp = family("schedule_vkitti")
print(f"the schedule from ground-truth training curtains, each family trained towards and tested with its own planner; "
      f"3D AP@0.5 moderate, mean [95 % t-interval] over seeds; DP - baseline: Welch")
for metric in ("R11", "R40"):
    key = f"3d/moderate/iou0.5/{metric}"
    print(f"\n{metric}: DP ({len(dp)} seeds) after 0 / 1 / 3 curtains: " + " / ".join(str(t_interval([r[k][key] for r in dp])) for k in (0, 1, 3)))
    for baseline in BASELINES:
        b = family(f"schedule_{baseline}_vkitti")
        if not b:
            print(f"{'':4}{baseline}: not run yet")
            continue
        cells = []
        for k in (0, 1, 3):
            a_k, b_k = [r[k][key] for r in dp], [r[k][key] for r in b]
            diff = welch(a_k, b_k) if len(b_k) > 1 else f"{sum(a_k) / len(a_k) - b_k[0]:+.1f} (one seed)"
            cells.append(f"k={k}: {t_interval(b_k)}, DP - it {diff}")
        print(f"{'':4}{baseline} ({len(b)} seeds): " + ";  ".join(cells))
        gain = lambda runs: [r[1][key] - r[0][key] for r in runs]  # noqa: E731  one curtain over none, each model
        print(f"{'':8}gain of one curtain over none (paired within each model): DP {t_interval(gain(dp))}, {baseline} "
              f"{t_interval(gain(b))}, DP's - {baseline}'s {welch(gain(dp), gain(b)) if len(b) > 1 else 'n/a'}")
PY
cat $here/compare.txt
# the random-trained models tested with DP curtains against their own random ones, paired (the seeds done)
seeds=$(for s in 0 1 2 3 4; do [ -f results/streets/runs/dp_schedule_random_vkitti_s$s/sweep_test.csv ] && echo $s; done)
python benchmarks/paired_sweeps.py --gain 1 --over 0 --seeds $seeds --a 'results/streets/runs/dp_schedule_random_vkitti_s{seed}' \
  --b 'results/streets/runs/schedule_random_vkitti_s{seed}' > $here/random_models_dp_vs_random.txt
