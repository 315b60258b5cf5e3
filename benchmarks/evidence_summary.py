"""Summarise ``evidence.py`` printouts of model families (one printout per seed and world): which of the cars a
curtain reached become detections.

    python benchmarks/evidence_summary.py --pattern 'results/streets/evidence/{family}_s{seed}_{world}.txt' \
        --family v5_ddp2_vkitti:0,1,2,3,4 v5_aug_ddp2_vkitti:0,1,2,3,4 --worlds test unseen

For each family and world whose printouts exist, the share of the reached moderate cars found (a detection at BEV
IoU >= 0.5) before and after the curtains: all of them, then by heading (aligned / oblique) and by whether the single
beam saw them (>= 3 of its points in the box; of those it missed only the share after is shown, almost none is found
before); mean [95 % t-interval] over the seeds, in percent, with the cars of each group (summed over the seeds).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from claims_stats import t_interval  # noqa: E402

#: the groups of an evidence.py printout this table reads: the reached moderate cars, then the four heading and
#: single-beam groups among them (of the cars the beam missed almost none is found before a curtain)
GROUPS = ("reached, moderate", "aligned, beam missed", "oblique, beam missed", "aligned, beam seen", "oblique, beam seen")


def read_groups(text: str) -> dict[str, tuple[int, float, float]]:
    """``{row label: (cars, found before, found after)}`` (shares in percent) of one evidence.py printout."""
    rows = {}
    for line in text.splitlines():
        for label in GROUPS:
            if line.startswith(label) and line[len(label):len(label) + 1] == " ":
                cars, before, after = line[len(label):].split()[:3]
                rows[label] = (int(cars), float(before.rstrip("%")), float(after.rstrip("%")))
    if set(rows) != set(GROUPS):
        raise ValueError(f"not an evidence.py printout with the heading split (lacks {sorted(set(GROUPS) - set(rows))})")
    return rows


def summary(pattern: str, families: dict[str, list[int]], worlds: list[str]) -> str:
    """The markdown table (see the module docstring) of the printouts ``pattern.format(family=, seed=, world=)``."""
    heads = ["family (seeds)", "world", *(f"{g}: {'after' if 'missed' in g else 'before → after'}" for g in GROUPS)]
    lines = ["| " + " | ".join(heads) + " |", "|" + "---|" * len(heads)]
    for family, seeds in families.items():
        for world in worlds:
            present = {s: p for s in seeds if (p := Path(pattern.format(family=family, seed=s, world=world))).is_file()}
            if not present:
                continue
            found, runs = list(present), [read_groups(p.read_text()) for p in present.values()]
            cells = [f"{family} ({','.join(map(str, found))})", world]
            for g in GROUPS:
                after = f"{t_interval([r[g][2] for r in runs])} ({sum(r[g][0] for r in runs)} cars)"
                cells.append(after if "missed" in g else f"{t_interval([r[g][1] for r in runs])} → {after}")
            lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--pattern", required=True, help="printout paths, with {family}, {seed} and {world}")
    parser.add_argument("--family", nargs="+", required=True, help="FAMILY:SEED,SEED,... (printouts missing are skipped)")
    parser.add_argument("--worlds", nargs="+", default=["test", "unseen"])
    args = parser.parse_args()
    families = {}
    for spec in args.family:
        name, _, seeds = spec.partition(":")
        families[name] = [int(s) for s in seeds.split(",")] if seeds else [0]
    print(summary(args.pattern, families, args.worlds), end="")


if __name__ == "__main__":
    main()
