"""Two evaluations of the same models, compared seed by seed: mean and 95 % t-interval of each AP and of the
paired difference, after each number of curtains, R11 and R40.

    python benchmarks/paired_sweeps.py --a 'results/findability_slab/memory_dp3_s{seed}' \
        --b 'results/claims_v3/runs/dp3_s{seed}' --seeds 0 1 2 3 4 [--metric 3d/moderate/iou0.5]

``--a`` / ``--b``: run folders (``{seed}`` is filled in) holding ``sweep_test.csv``. Also prints, for each side,
the paired gain of ``--gain`` curtains over ``--over`` (default 3 over 1: do more curtains add?). ``--welch``
compares two families of models instead (e.g. two trainings, one model per seed each): the difference's interval is
then Welch's, as the claims study's, not paired.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from claims_stats import paired, read_sweep, t_interval, welch  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--a", required=True, help="run folder pattern of the first evaluation, with {seed}")
    parser.add_argument("--b", required=True, help="run folder pattern of the second evaluation, with {seed}")
    parser.add_argument("--seeds", type=int, nargs="+", required=True)
    parser.add_argument("--metric", default="3d/moderate/iou0.5")
    parser.add_argument("--gain", type=int, default=3, help="curtains of the gain ...")
    parser.add_argument("--over", type=int, default=1, help="... over this many curtains")
    parser.add_argument("--welch", action="store_true", help="a and b are different models: Welch's interval of a - b")
    args = parser.parse_args()
    paths = {side: [Path(pattern.format(seed=s)) / "sweep_test.csv" for s in args.seeds]
             for side, pattern in (("a", args.a), ("b", args.b))}
    missing = [str(p) for side in paths.values() for p in side if not p.is_file()]
    if missing:
        sys.exit(f"error: no test sweep in {', '.join(missing)} (run those evaluations first, or leave their seeds out)")
    sweeps = {side: [read_sweep(p) for p in ps] for side, ps in paths.items()}
    curtains = min(len(rows) for side in sweeps.values() for rows in side)
    print(f"{args.metric}, {len(args.seeds)} seeds {args.seeds}: a = {args.a}, b = {args.b}; mean [95 % t-interval]")
    difference = welch if args.welch else paired
    print(f"{'curtains':>8}{'':>5}{'a':>32}{'b':>32}{'a - b (Welch)' if args.welch else 'a - b (paired)':>32}")
    for ap in ("R11", "R40"):
        key = f"{args.metric}/{ap}"
        for k in range(curtains):
            a = [rows[k][key] for rows in sweeps["a"]]
            b = [rows[k][key] for rows in sweeps["b"]]
            print(f"{k:>8}{ap:>5}{str(t_interval(a)):>32}{str(t_interval(b)):>32}{str(difference(a, b)):>32}")
        for side in ("a", "b"):
            hi = [rows[args.gain][key] for rows in sweeps[side]]
            lo = [rows[args.over][key] for rows in sweeps[side]]
            print(f"{'':>8}{ap:>5}  {side}: {args.gain} curtains over {args.over}: {paired(hi, lo)}")


if __name__ == "__main__":
    main()
