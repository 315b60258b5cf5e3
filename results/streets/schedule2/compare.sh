#!/usr/bin/env bash
# Issue 23, one change against the two-process main job (ddp2_vkitti[_s<seed>]): the schedule from ground-truth to
# DP training curtains (schedule2_vkitti[_s<seed>]: planner=oracle, oracle_fraction 1 -> 0 over the 3000 steps), and
# the same schedule on one process at 1500 steps (schedule_vkitti[_s<seed>], results/findability.md), every seed done
# of each. 3D AP@0.5 moderate on the held-out test world after 0 / 1 / 3 DP curtains, with curtain memory, with the
# error oracle's curtains, and on the unseen world; mean [95 % t-interval] over seeds; differences by Welch
# (compare.txt). The one-process schedule's unseen runs used curtain memory, so its unseen rows are left out.
# `compare.sh v5_` compares the same families on the v5 worlds (v5_ddp2_vkitti, v5_schedule2_vkitti; compare_v5.txt).
cd "$(dirname "$0")/../../.." && here=results/streets/schedule2 prefix=${1:-}
out=$here/compare${prefix:+_${prefix%_}}.txt
python - "$prefix" > $out <<'PY'
import sys
from pathlib import Path
sys.path.insert(0, "benchmarks")
from claims_stats import read_sweep, t_interval, welch, world_rows
runs, prefix = Path("results/streets/runs"), sys.argv[1]
suffix = lambda s: f"_s{s}" if s else ""
def family(dirs):
    """{seed: {role: sweep}} for the seeds whose runs of every role are done; dirs: role -> (seed -> run name)."""
    out = {}
    for s in range(5):
        paths = {role: runs / name(s) / "sweep_test.csv" for role, name in dirs.items()}
        if all(p.is_file() for p in paths.values()):
            out[s] = {role: read_sweep(p) for role, p in paths.items()}
    return out
families = {
    "main job, 2 processes, 3000 steps (ddp2)": family({"dp": lambda s: f"{prefix}ddp2_vkitti{suffix(s)}",
                                                       "errors": lambda s: f"errors_{prefix}ddp2_vkitti{suffix(s)}",
                                                       "unseen": lambda s: f"unseen_{prefix}ddp2_vkitti{suffix(s)}"}),
    "schedule, 2 processes, 3000 steps (schedule2)": family({"dp": lambda s: f"{prefix}schedule2_vkitti{suffix(s)}",
                                                            "errors": lambda s: f"errors_{prefix}schedule2_vkitti{suffix(s)}",
                                                            "memory": lambda s: f"memory_{prefix}schedule2_vkitti{suffix(s)}",
                                                            "unseen": lambda s: f"unseen_{prefix}schedule2_vkitti{suffix(s)}"}),
    "schedule, 1 process, 1500 steps (schedule)": family({"dp": lambda s: f"dp_{prefix}schedule_vkitti{suffix(s)}",
                                                         "errors": lambda s: f"errors_{prefix}schedule_vkitti{suffix(s)}",
                                                         "memory": lambda s: f"memory_{prefix}schedule_vkitti{suffix(s)}"}),
}
def rows(fam, key):
    r = {}
    get = lambda role, k: [f[role][k][key] for f in fam.values()]
    for k in (0, 1, 3):
        r[f"test k={k}"] = get("dp", k)
    r["one curtain adds"] = [b - a for a, b in zip(get("dp", 0), get("dp", 1))]
    r["three over one"] = [b - a for a, b in zip(get("dp", 1), get("dp", 3))]
    r["error oracle adds (k=1)"] = [b - a for a, b in zip(get("errors", 0), get("errors", 1))]
    r["DP - error oracle (k=1)"] = [a - b for a, b in zip(get("dp", 1), get("errors", 1))]
    if all("memory" in f for f in fam.values()):
        r["memory: test k=3"] = get("memory", 3)
        r["memory: three over one"] = [b - a for a, b in zip(get("memory", 1), get("memory", 3))]
    if all("unseen" in f for f in fam.values()):
        both = world_rows([f["dp"] for f in fam.values()], [f["unseen"] for f in fam.values()], key)
        r.update({row: both[row] for row in ("unseen k=0", "unseen k=1", "retention at 0 (%)")})
    return r
fmt = lambda v: str(t_interval(v)) if len(v) > 1 else f"{v[0]:.1f} (one seed)"
print("3D AP@0.5 moderate, mean [95 % t-interval] over seeds; differences: Welch")
for metric in ("R11", "R40"):
    key = f"3d/moderate/iou0.5/{metric}"
    print(f"\n{metric}")
    values = {name: rows(fam, key) for name, fam in families.items() if fam}
    for name, v in values.items():
        print(f"  {name} (seeds {list(families[name])})")
        for row, vals in v.items():
            print(f"    {row:<26}{fmt(vals):<22}per seed: {' / '.join(f'{x:.1f}' for x in vals)}")
    new = "schedule, 2 processes, 3000 steps (schedule2)"
    for base in [n for n in values if n != new]:
        if new not in values:
            break
        print(f"  schedule2 - {base}")
        for row in values[new]:
            a, b = values[base].get(row, []), values[new][row]
            print(f"    {row:<26}{welch(b, a) if len(a) > 1 and len(b) > 1 else 'n/a (fewer than two seeds)'}")
PY
cat $out
