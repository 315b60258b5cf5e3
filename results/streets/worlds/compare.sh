#!/usr/bin/env bash
# Issue 21, item 3, one change at a time: the two-process main job on the v3 worlds (ddp2_vkitti[_s<seed>]), on the v4
# worlds (v4_ddp2_vkitti[_s<seed>]: street angle and vehicle headings fit to KITTI's drives) and on the v5 worlds
# (v5_ddp2_vkitti[_s<seed>]: v4 with KITTI's vehicle sizes and class mix) and on the candidate v6 worlds
# (v6_ddp2_vkitti[_s<seed>]: v5 with the street layout's contradicted knobs set from their sources, LAYOUT_V6 in
# benchmarks/streets.py), every seed done of each. 3D AP@0.5 moderate
# after 0 / 1 / 3 DP curtains on each family's own held-out test world and on the unseen world, retention (unseen /
# test at 0 curtains), the error oracle's one curtain (errors_<run>); mean [95 % t-interval] over seeds, each world
# against the one before by Welch (compare.txt). The test worlds differ; the unseen world is the same frames in v3 and
# v4, and the same streets with v5's vehicle sizes in v5. v6's test and unseen worlds are v5's streets with v6's
# pedestrians: the same cars, a few of them with another occlusion level (results/streets.md §18).
cd "$(dirname "$0")/../../.." && here=results/streets/worlds
python - > $here/compare.txt <<'PY'
import sys
from pathlib import Path
sys.path.insert(0, "benchmarks")
from claims_stats import seed_family, t_interval, welch, world_rows
runs = Path("results/streets/runs")
family = lambda name: seed_family(runs, name, ("unseen", "errors"))
families = {f"{v} worlds ({name})": family(name) for v, name in (("v3", "ddp2_vkitti"), ("v4", "v4_ddp2_vkitti"), ("v5", "v5_ddp2_vkitti"),
                                                                        ("v6", "v6_ddp2_vkitti"))}
print("3D AP@0.5 moderate, mean [95 % t-interval] over seeds; each world against the one before: Welch")
for metric in ("R11", "R40"):
    key = f"3d/moderate/iou0.5/{metric}"
    print(f"\n{metric}")
    values = {}
    for name, fam in families.items():
        v = world_rows([f[1] for f in fam], [f[2] for f in fam], key)
        v["test: three over one"] = [f[1][3][key] - f[1][1][key] for f in fam]
        v["test: error oracle adds"] = [f[3][1][key] - f[3][0][key] for f in fam]
        v["test: DP - errors at k=1"] = [f[1][1][key] - f[3][1][key] for f in fam]  # paired: the same models
        values[name] = v
        print(f"  {name} (seeds {[f[0] for f in fam]})")
        for row, vals in v.items() if fam else ():
            print(f"    {row:<26}{t_interval(vals) if len(vals) > 1 else f'{vals[0]:.1f} (one seed)'}   per seed: {' / '.join(f'{x:.1f}' for x in vals)}")
    names = list(values)
    for before, after in zip(names, names[1:]):
        print(f"  {after.split()[0]} - {before.split()[0]}")
        for row in values[before]:
            a, b = values[before][row], values[after].get(row, [])
            print(f"    {row:<26}{welch(b, a) if len(a) > 1 and len(b) > 1 else 'n/a (fewer than two seeds)'}")
PY
cat $here/compare.txt
