#!/usr/bin/env bash
# Ten DP curtains with curtain memory on the schedule's two-process models (run.sh), every seed done: 3D AP@0.5
# moderate after k curtains, the paired gain over none, and against the error oracle's single curtain
# (errors_schedule2_vkitti[_s<seed>]) and three DP curtains without memory (schedule2_vkitti[_s<seed>]) (compare.txt).
cd "$(dirname "$0")/../../../.." && here=results/streets/schedule2/k10
python - > $here/compare.txt <<'PY'
import sys
from pathlib import Path
sys.path.insert(0, "benchmarks")
from claims_stats import read_sweep, t_interval
here, runs = Path("results/streets/schedule2/k10"), Path("results/streets/runs")
seeds = [s for s in range(5) if (here / f"memory_s{s}" / "sweep_test.csv").is_file()]
name = lambda s: "schedule2_vkitti" + (f"_s{s}" if s else "")
memory = [read_sweep(here / f"memory_s{s}" / "sweep_test.csv") for s in seeds]
oracle = [read_sweep(runs / f"errors_{name(s)}" / "sweep_test.csv") for s in seeds]
plain = [read_sweep(runs / name(s) / "sweep_test.csv") for s in seeds]
print(f"3D AP@0.5 moderate, DP with curtain memory, seeds {seeds}: mean [95 % t-interval]; gains paired over seeds")
for ap in ("R11", "R40"):
    key = f"3d/moderate/iou0.5/{ap}"
    print(f"\n{ap}")
    for k in (0, 1, 3, 5, 10):
        v = [m[k][key] for m in memory]
        gain = [m[k][key] - m[0][key] for m in memory]
        print(f"  after {k:>2}: {str(t_interval(v)):<22} over none: {str(t_interval(gain)):<22} per seed: "
              + " / ".join(f"{x:.1f}" for x in v))
    print(f"  10 with memory - error oracle's one: {t_interval([m[10][key] - o[1][key] for m, o in zip(memory, oracle)])}")
    print(f"  10 with memory - 3 without:          {t_interval([m[10][key] - p[3][key] for m, p in zip(memory, plain)])}")
PY
