"""Summarise ``curtain_diagnostics.py`` printouts of several models (one per seed) on two worlds, per car subset.

    python benchmarks/subset_summary.py --pattern 'results/streets/distance/dp3_s{seed}_{world}.txt' \
        --worlds test unseen --subsets seen missed near far

For each subset: its moderate cars on each world (seed 0's printout), the 3D AP@0.5 moderate at 0 curtains on each
world (mean and 95 % t-interval over the seeds, R11 and R40), the mean ratio of the second world's R11 to the
first's, and the paired gain of one curtain on each world (R11).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from claims_stats import t_interval  # noqa: E402
from curtain_diagnostics import SUBSETS, read_report  # noqa: E402


def summary(pattern: str, worlds: tuple[str, str], subsets: list[str], seeds: list[int], label: str) -> str:
    """The table (see the module docstring) of the printouts ``pattern.format(seed=, world=)``."""
    rows = {}  # (world, subset) -> per seed [moderate cars, R11 and R40 at k=0, R11 and R40 at k=1]
    for s in seeds:
        for world in worlds:
            _, aps = read_report(Path(pattern.format(seed=s, world=world)).read_text())
            for (_, subset), (moderate, per_k) in aps.items():
                rows.setdefault((world, subset), []).append([moderate, *per_k[0], *per_k[1]])
    a, b = worlds
    subsets = subsets or [subset for subset in SUBSETS if (a, subset) in rows and (b, subset) in rows]  # older printouts lack "all"
    heads = [f"{a}, k=0 R11", f"{b}, k=0 R11", f"{b}/{a}", f"{a}, k=0 R40", f"{b}, k=0 R40", f"{a} +1 curtain R11", f"{b} +1 R11"]
    table = []
    for subset in subsets:
        t, u = rows[(a, subset)], rows[(b, subset)]
        ratio = [y[1] / x[1] if x[1] else float("nan") for x, y in zip(t, u)]
        cells = [t_interval([r[1] for r in t]), t_interval([r[1] for r in u]), f"{sum(ratio) / len(ratio):.0%} ",
                 t_interval([r[2] for r in t]), t_interval([r[2] for r in u]), t_interval([r[3] - r[1] for r in t]),
                 t_interval([r[3] - r[1] for r in u])]
        table.append((f"{subset:<8}{f'{t[0][0]:.0f} / {u[0][0]:.0f}':>14}", [str(c) for c in cells]))
    # room for long world names and for one seed's "(n=1: interval unknown)"
    widths = [max(w, len(h) + 2, *(len(cells[i]) + 2 for _, cells in table))
              for i, (w, h) in enumerate(zip((20, 20, 13, 20, 20, 22, 18), heads))]
    lines = [f"3D AP@0.5 moderate, {label}, mean [95 % t-interval] over seeds",
             f"{'subset':<8}{'moderate cars':>14}" + "".join(f"{h:>{w}}" for h, w in zip(heads, widths))]
    lines += [first + "".join(f"{c:>{w}}" for c, w in zip(cells, widths)) for first, cells in table]
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--pattern", required=True, help="printout paths, with {seed} and {world}")
    parser.add_argument("--worlds", nargs=2, required=True, help="the reference world, then the one compared with it")
    parser.add_argument("--subsets", nargs="+", choices=SUBSETS, help="default: every subset the printouts hold")
    parser.add_argument("--seeds", type=int, nargs="+", default=list(range(5)))
    parser.add_argument("--label", default="the claims study's five main models (dp3_s0..4)")
    args = parser.parse_args()
    print(summary(args.pattern, tuple(args.worlds), args.subsets, args.seeds, args.label), end="")


if __name__ == "__main__":
    main()
