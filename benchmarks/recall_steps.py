"""Where a curtain's AP gain comes from on the precision-recall curve: a higher precision at the recalls already
reached, or a recall tenth reached for the first time (AP11 samples recall only at 0, 0.1, ..., 1, so the largest
recall crossing a tenth moves AP11 by the precision there over 11, up to 9.09 points, where AP_R40 moves by 1/40 of
it per sample point).

    python benchmarks/recall_steps.py DIR [DIR ...] [--metric 3d --difficulty moderate --iou 0.5]

Each DIR is an evaluation's output folder holding ``sweep_test_kitti/{gt,k0,k1,...}`` (the test sweep run with
``callbacks.sweep.export_kitti=true``; ``results/streets/recall/run.sh`` makes them). Prints per DIR and number of
curtains k: AP11, AP_R40, the largest recall reached (the last sample point with a precision), the precision at
recall 0.1 .. 1.0; then the gain of each k over k - 1 split into the two parts, AP11 and AP_R40.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from lc_active.evaluation.kitti import precision_curve
from lc_active.evaluation.kitti_labels import read_label_folder

AP11_POINTS = np.arange(0, 41, 4)
R40_POINTS = np.arange(1, 41)


def ap(curve: np.ndarray, points: np.ndarray) -> float:
    """AP in percent of an interpolated (41,) curve on the sample ``points`` (AP11_POINTS: AP11; R40_POINTS: AP_R40)."""
    return float(curve[points].mean() * 100)


def recall_reached(curve: np.ndarray) -> float:
    """Largest recall (sample point / 40) at which the interpolated (41,) curve has a precision, 0 if none."""
    nonzero = np.flatnonzero(curve > 0)
    return float(nonzero[-1]) / 40 if len(nonzero) else 0.0


def split_gain(before: np.ndarray, after: np.ndarray, points: np.ndarray) -> tuple[float, float]:
    """(shared, new) parts, in AP points, of the AP change from curve ``before`` to ``after`` (both (41,),
    interpolated) on the sample ``points`` (AP11_POINTS or R40_POINTS): ``new`` is the precision ``after`` has at
    points where ``before`` had none (recalls reached for the first time), ``shared`` the change at the others;
    they add up to the AP change. A recall range that shrinks shows as a negative ``new``."""
    b, a = before[points], after[points]
    fresh = (b == 0) & (a > 0)
    lost = (b > 0) & (a == 0)
    scale = 100 / len(points)
    new = (a[fresh].sum() - b[lost].sum()) * scale
    return float((a - b).sum() * scale - new), float(new)


def curves_of(folder: Path, metric: str, difficulty: str, iou: float) -> list[np.ndarray]:
    """The (41,) curve after k = 0, 1, ... curtains of one exported test sweep."""
    root = folder / "sweep_test_kitti"
    if not (root / "gt").is_dir():
        sys.exit(f"error: {root}/gt not found: evaluate with callbacks.sweep.export_kitti=true "
                 "(results/streets/recall/run.sh)")
    frames, gts, _ = read_label_folder(root / "gt")
    out = []
    for k in range(len(list(root.glob("k*")))):
        _, dts, _ = read_label_folder(root / f"k{k}", frames, detections=True)
        out.append(precision_curve(gts, dts, metric=metric, difficulty=difficulty, iou=iou))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("dirs", nargs="+", type=Path)
    parser.add_argument("--metric", default="3d", choices=("bbox", "bev", "3d"))
    parser.add_argument("--difficulty", default="moderate")
    parser.add_argument("--iou", type=float, default=0.5)
    args = parser.parse_args()
    print(f"{args.metric} AP@{args.iou:g} {args.difficulty}: interpolated precision at recall 0.1 .. 1.0 "
          "(AP11 sums them with recall 0, over 11); a gain over k - 1 = shared (precision at recalls both reach) "
          "+ new (recall tenths, or for R40 fortieths, reached first)")
    every = []
    for folder in args.dirs:
        curves = curves_of(folder, args.metric, args.difficulty, args.iou)
        every.append(curves)
        print(f"\n{folder}")
        print(f"  {'k':>2} {'AP11':>6} {'R40':>6} {'recall':>7}  precision at recall 0.1 .. 1.0"
              f"{'':>27}AP11 gain: shared + new    R40 gain: shared + new")
        for k, c in enumerate(curves):
            row = (f"  {k:>2} {ap(c, AP11_POINTS):6.1f} {ap(c, R40_POINTS):6.1f} "
                   f"{recall_reached(c):7.3f}  " + " ".join(f"{p:.2f}" for p in c[AP11_POINTS[1:]]))
            if k:
                s11, n11 = split_gain(curves[k - 1], c, AP11_POINTS)
                s40, n40 = split_gain(curves[k - 1], c, R40_POINTS)
                row += f"   {s11 + n11:+5.1f} = {s11:+5.1f} {n11:+5.1f}      {s40 + n40:+5.1f} = {s40:+5.1f} {n40:+5.1f}"
            print(row)
    if len(every) > 1:
        print_means(every)


def print_means(every: list[list[np.ndarray]]) -> None:
    """Means over the folders (seeds) of the recall reached after k curtains and of the two parts of the gains
    of 1 curtain over 0 and of the last over 1."""
    ks = min(len(curves) for curves in every)
    print(f"\nmean over the {len(every)} folders: recall reached after k = 0..{ks - 1}: "
          + " / ".join(f"{np.mean([recall_reached(c[k]) for c in every]):.3f}" for k in range(ks)))
    for hi, lo in [(1, 0)] + ([(ks - 1, 1)] if ks > 2 else []):
        for name, points in (("AP11", AP11_POINTS), ("R40", R40_POINTS)):
            parts = np.array([split_gain(c[lo], c[hi], points) for c in every])  # (folders, 2)
            print(f"  {hi} curtains over {lo}, {name}: {parts.sum(1).mean():+.1f} = shared {parts[:, 0].mean():+.1f} "
                  f"+ new {parts[:, 1].mean():+.1f}  (new per folder: {' '.join(f'{x:+.1f}' for x in parts[:, 1])})")


if __name__ == "__main__":
    main()
