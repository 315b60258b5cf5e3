"""Summarise ``curtain_diagnostics.py`` printouts of model families (one printout per seed) on the cars the single
beam missed and those it saw.

    python benchmarks/missed_summary.py --compare mixed \\
        --models 'dp3=results/findability_slab/mixed_seeds/dp3_s[0-9].txt' 'mixed=results/findability_slab/mixed_seeds/mixed_s[0-9].txt'

Per family (in the order given): how many seeds and the share of the missed cars that a curtain reaches (mean and 95 %
t-interval over the seeds). Then, for the ``missed`` and ``seen`` cars after 3 and after 1 curtain, R11 and R40, the
``--compare`` family's AP against each other family's, with Welch's interval of the difference.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from claims_stats import t_interval, welch  # noqa: E402
from curtain_diagnostics import read_report  # noqa: E402


def summary(models: dict[str, list[Path]], compare: str) -> str:
    """The summary (see the module docstring) of the printouts ``models[name]`` (one per seed)."""
    ap, reach = {}, {}  # (model, subset) -> per seed [(R11, R40) at k = 0..3]; model -> per seed share reached
    for model, files in models.items():
        for f in files:
            reached, aps = read_report(f.read_text())
            reach.setdefault(model, []).append(reached["dp"])
            for (_, subset), (_, per_k) in aps.items():
                ap.setdefault((model, subset), []).append(per_k)
    lines = ["three DP curtains with curtain memory, 200 test frames; mean [95 % t-interval] over seeds; a - b: Welch"]
    for model, shares in reach.items():
        lines.append(f"{model}: {len(shares)} seeds, cars without a beam point that a curtain reaches: {t_interval(shares)} %")
    for subset in ("missed", "seen"):
        for k, r, what in ((3, 0, "R11, 3 curtains"), (3, 1, "R40, 3 curtains"), (1, 0, "R11, 1 curtain"), (1, 1, "R40, 1 curtain")):
            a = [per_k[k][r] for per_k in ap.get((compare, subset), [])]
            for other in (m for m in models if m != compare):
                b = [per_k[k][r] for per_k in ap.get((other, subset), [])]
                if a and b:
                    lines.append(f"AP on {subset} cars, {what}: {compare} {t_interval(a)}, {other} {t_interval(b)}, "
                                 f"{compare} - {other} {welch(a, b) if min(len(a), len(b)) > 1 else 'n/a'}")
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--models", nargs="+", required=True, help="NAME=GLOB: a family's printouts, one per seed")
    parser.add_argument("--compare", required=True, help="the family compared against each of the others")
    args = parser.parse_args()
    models = {}
    for spec in args.models:
        name, _, pattern = spec.partition("=")
        models[name] = sorted(Path().glob(pattern))
    if args.compare not in models:
        parser.error(f"--compare {args.compare!r} is none of the --models {list(models)}")
    print(summary(models, args.compare), end="")


if __name__ == "__main__":
    main()
