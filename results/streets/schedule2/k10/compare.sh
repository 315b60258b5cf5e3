#!/usr/bin/env bash
# Ten DP curtains on the schedule's two-process models with and without curtain memory (run.sh), every seed done:
# 3D AP@0.5 moderate after k curtains, the paired gain over none, memory against none at each k, and ten curtains
# against the error oracle's single one (errors_FAMILY[_s<seed>]) (OUT/compare.txt).
#   bash results/streets/schedule2/k10/compare.sh [FAMILY OUT]   # the defaults as run.sh's
cd "$(dirname "$0")/../../../.." && family=${1:-schedule2_vkitti} here=${2:-results/streets/schedule2/k10}
python - "$family" "$here" > $here/compare.txt <<'PY'
import sys
from pathlib import Path
sys.path.insert(0, "benchmarks")
from claims_stats import read_sweep, t_interval
family, here, runs = sys.argv[1], Path(sys.argv[2]), Path("results/streets/runs")
seeds = [s for s in range(5) if all((here / f"{v}_s{s}" / "sweep_test.csv").is_file() for v in ("memory", "plain"))]
name = lambda s: family + (f"_s{s}" if s else "")
sweeps = {v: [read_sweep(here / f"{v}_s{s}" / "sweep_test.csv") for s in seeds] for v in ("memory", "plain")}
oracle = [read_sweep(runs / f"errors_{name(s)}" / "sweep_test.csv") for s in seeds]
cell = lambda xs: f"{str(t_interval(xs)):<22}"
print(f"3D AP@0.5 moderate, ten DP curtains with curtain memory and without (the paper's planner), seeds {seeds}:")
print("mean [95 % t-interval]; gains and differences paired over seeds")
for ap in ("R11", "R40"):
    key = f"3d/moderate/iou0.5/{ap}"
    print(f"\n{ap}{'':>10}{'memory':<22}{'over none':<22}{'without memory':<22}{'over none':<22}memory - without")
    for k in (0, 1, 3, 5, 10):
        m, p = ([r[k][key] for r in sweeps[v]] for v in ("memory", "plain"))
        m0, p0 = ([r[0][key] for r in sweeps[v]] for v in ("memory", "plain"))
        print(f"  after {k:>2}: " + cell(m) + cell([a - b for a, b in zip(m, m0)]) + cell(p)
              + cell([a - b for a, b in zip(p, p0)]) + cell([a - b for a, b in zip(m, p)]))
    for v in ("memory", "plain"):
        print(f"  ten curtains ({v}) - the error oracle's one: "
              f"{t_interval([r[10][key] - o[1][key] for r, o in zip(sweeps[v], oracle)])}")
PY
