#!/usr/bin/env bash
# The v5 study's main models (runs/dp3_s<seed>, benchmarks/reproduce.py --study v5) are the two-process main job at
# seeds 0..4 again: the same training command as results/streets/runs/v5_ddp2_vkitti[_s<seed>] (run by
# benchmarks/streets.py an hour or more earlier; there with eval_curtains=3, here with the sweep after 0..10). Does the
# same command on this machine type give the same numbers? Compares, per seed done in both: every logged training and
# validation row of csv/metrics.csv (the test columns left out: the two sweeps differ in length), the validation sweep,
# and test rows 0..3 (same_as_streets.txt).
cd "$(dirname "$0")/../.." && python - > results/claims_v5/same_as_streets.txt <<'PY'
import csv
from pathlib import Path
study, streets = Path("results/claims_v5/runs"), Path("results/streets/runs")
def rows(path, keep=lambda row: True):
    with open(path) as f:
        return [{k: v for k, v in r.items() if not k.startswith("test/")} for r in csv.DictReader(f) if keep(r)]
for s in range(5):
    a, b = study / f"dp3_s{s}", streets / ("v5_ddp2_vkitti" + (f"_s{s}" if s else ""))
    if not all((d / "sweep_test.csv").is_file() for d in (a, b)):
        print(f"seed {s}: not done in both")
        continue
    trained = lambda r: not any(r[k] for k in r if k.startswith("test/"))
    ma, mb = (rows(d / "csv" / "version_0" / "metrics.csv", trained) for d in (a, b))
    val = [(d / "sweep_val.csv").read_text() for d in (a, b)]
    test = [(d / "sweep_test.csv").read_text().splitlines()[:5] for d in (a, b)]
    same = {"training/validation rows": ma == mb, "validation sweep": val[0] == val[1], "test rows 0..3": test[0] == test[1]}
    print(f"seed {s}: {len(ma)} logged rows against {len(mb)}; " + "; ".join(f"{k} {'equal' if v else 'DIFFER'}" for k, v in same.items()))
PY
cat results/claims_v5/same_as_streets.txt
