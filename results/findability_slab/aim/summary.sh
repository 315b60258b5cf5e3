#!/usr/bin/env bash
# Summary over the seeds done of run.sh's printouts (summary.txt): per first-curtain planner, 3D AP@0.5 moderate after
# one curtain on all / seen / missed cars, its gain over none (paired: the same models), and that gain's share of the
# error oracle's; then where the first curtain goes (curtain_aim.py). Mean [95 % t-interval] over seeds.
cd "$(dirname "$0")/../../.." && here=results/findability_slab/aim
python - > $here/summary.txt <<'PY'
import re, sys
from pathlib import Path
sys.path.insert(0, "benchmarks")
from claims_stats import paired, t_interval
from curtain_diagnostics import read_report
here = Path("results/findability_slab/aim")
families = [("DP (entropy, the paper)", "dp", "dp"), ("error oracle", "oracle_errors", "oracle_errors"),
            ("ground truth, every car", "oracle_all", "oracle"), ("ground truth, only the cars the beam saw", "oracle_seen", "oracle"),
            ("ground truth, only the cars the beam missed", "oracle_missed", "oracle")]
seeds = [s for s in range(5) if all((here / f"{f}_s{s}.txt").is_file() for _, f, _ in families)]
aps = {f: [read_report((here / f"{f}_s{s}.txt").read_text())[1] for s in seeds] for _, f, _ in families}
print(f"first curtain, 200 test frames, the schedule's models (seeds {seeds}); 3D AP@0.5 moderate, mean [95 % t-interval]")
for r, metric in ((0, "R11"), (1, "R40")):
    errors = [a[("oracle_errors", "all")][1][1][r] - a[("oracle_errors", "all")][1][0][r] for a in aps["oracle_errors"]]
    print(f"\n{metric}: {'first curtain by':<46}{'all, k=1':>20}{'gain over k=0':>22}{'share of error oracle':>23}"
          f"{'seen, k=1':>20}{'missed, k=1':>20}")
    for label, f, planner in families:
        cell = lambda subset, k: [a[(planner, subset)][1][k][r] for a in aps[f]]  # noqa: E731
        gain = paired(cell("all", 1), cell("all", 0))
        share = sum(gain_s for gain_s in (x - y for x, y in zip(cell("all", 1), cell("all", 0)))) / sum(errors)
        print(f"{'':5}{label:<46}{str(t_interval(cell('all', 1))):>20}{str(gain):>22}{share:>22.0%} "
              f"{str(t_interval(cell('seen', 1))):>20}{str(t_interval(cell('missed', 1))):>20}")
aims = [s for s in range(5) if (here / f"aim_s{s}.txt").is_file() and "peaks on" in (here / f"aim_s{s}.txt").read_text()]
rows, peaks = {}, {}
for s in aims:
    for line in (here / f"aim_s{s}.txt").read_text().splitlines():
        w = line.split()
        if len(w) >= 5 and w[2].endswith("%") and w[1].isdigit():
            rows.setdefault(w[0], []).append([float(w[i].rstrip("%")) for i in (2, 3, 4)])
        m = re.match(r"(seen|missed)\s+(\d+) cars\s+peaks on\s+([\d.]+)% .* utility ([\d.]+) inside / ([\d.]+) elsewhere", line)
        if m:
            peaks.setdefault(m[1], []).append([float(m[i]) for i in (3, 4, 5)])
print(f"\nwhere the first curtain goes (benchmarks/curtain_aim.py, seeds {aims}): share of the cars in range whose footprint it crosses, "
      "that return a point, and of the crossed ones that return")
for planner, values in rows.items():
    print(f"{'':5}{planner:<16}" + "".join(f"{name} {t_interval([v[i] for v in values])} %   " for i, name in
                                           enumerate(("crossed", "returned", "crossed: returned"))))
print("the first look's entropy map on the rays through each car: share of the rays where the car holds the ray's largest "
      "utility; the mean largest utility inside the car / elsewhere on those rays (bits)")
for subset, values in peaks.items():
    bits = lambda i: f"{sum(v[i] for v in values) / len(values):.3f} ({min(v[i] for v in values):.3f}-{max(v[i] for v in values):.3f})"  # noqa: E731
    print(f"{'':5}{subset:<8} peaks on {t_interval([v[0] for v in values])} %   inside {bits(1)}   elsewhere {bits(2)} (mean, range over seeds)")
PY
cat $here/summary.txt
