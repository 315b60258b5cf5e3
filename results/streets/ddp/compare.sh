#!/usr/bin/env bash
# Issues 21 and 23: the main job on both cores (ddp2_vkitti[_s<seed>]: trainer=ddp_cpu, two one-thread processes of one
# cloud each, so the same global batch of 2, and 3000 steps) against the main job (1500 steps on one core:
# results/claims_v3/runs/dp3_s<seed>) and the main job at 4500 steps (long_frozen_vkitti[_s<seed>]), every seed done
# of each, on the held-out test world and the unseen world (unseen_<run>), 3D AP@0.5 moderate after 0 / 1 / 3 DP
# curtains, mean [95 % t-interval]; the retention (unseen / test at 0 curtains, per seed); the error oracle's gain
# on the two-process models (errors_<run>) and the DP's curtain against it (paired); differences by Welch (compare.txt).
cd "$(dirname "$0")/../../.." && here=results/streets/ddp
python - > $here/compare.txt <<'PY'
import sys
from pathlib import Path
sys.path.insert(0, "benchmarks")
from claims_stats import read_sweep, t_interval, welch, world_rows
runs, claims = Path("results/streets/runs"), Path("results/claims_v3/runs")
def family(test_dir, unseen_dir, errors_dir=None):
    out = []
    for s in range(5):
        paths = [test_dir(s), unseen_dir(s)] + ([errors_dir(s)] if errors_dir else [])
        if all((p / "sweep_test.csv").is_file() for p in paths):
            out.append((s, *[read_sweep(p / "sweep_test.csv") for p in paths]))
    return out
suffix = lambda s: f"_s{s}" if s else ""
families = {
    "main job, 1500 steps, 1 process": family(lambda s: claims / f"dp3_s{s}", lambda s: runs / f"unseen_dp3_s{s}"),
    "main job, 3000 steps, 2 processes": family(lambda s: runs / f"ddp2_vkitti{suffix(s)}", lambda s: runs / f"unseen_ddp2_vkitti{suffix(s)}",
                                                lambda s: runs / f"errors_ddp2_vkitti{suffix(s)}"),
    "main job, 4500 steps, 1 process": family(lambda s: runs / f"long_frozen_vkitti{suffix(s)}", lambda s: runs / f"unseen_long_frozen_vkitti{suffix(s)}"),
}
print("3D AP@0.5 moderate, mean [95 % t-interval] over seeds; differences: Welch")
for metric in ("R11", "R40"):
    key = f"3d/moderate/iou0.5/{metric}"
    print(f"\n{metric}")
    values = {}
    for name, fam in families.items():
        v = world_rows([f[1] for f in fam], [f[2] for f in fam], key)
        v["test: three over one"] = [f[1][3][key] - f[1][1][key] for f in fam]
        if fam and len(fam[0]) > 3:
            v["test: error oracle adds"] = [f[3][1][key] - f[3][0][key] for f in fam]
            v["test: DP - errors at k=1"] = [f[1][1][key] - f[3][1][key] for f in fam]  # paired: the same models
        values[name] = v
        print(f"  {name} (seeds {[f[0] for f in fam]})")
        if not fam:
            continue
        for row, vals in v.items():
            print(f"    {row:<26}{t_interval(vals) if len(vals) > 1 else f'{vals[0]:.1f} (one seed)'}   per seed: {' / '.join(f'{x:.1f}' for x in vals)}")
    base = "main job, 1500 steps, 1 process"
    for other in [n for n in values if n != base]:
        print(f"  {other} - {base}")
        for row in values[base]:
            a, b = values[base][row], values[other].get(row, [])
            print(f"    {row:<26}{welch(b, a) if len(a) > 1 and len(b) > 1 else 'n/a (fewer than two seeds)'}")
PY
cat $here/compare.txt
