"""benchmarks/curtain_diagnostics.py: AP on a subset of the cars, by relabelling the others as KITTI's neutral class."""

import sys
from pathlib import Path

import numpy as np
import torch

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "benchmarks"))
import curtain_diagnostics as D  # noqa: E402

from lc_active.evaluation.kitti import counted_gt, evaluate, gt_to_kitti_anno  # noqa: E402


def frame(boxes: list[list[float]]) -> dict[str, np.ndarray]:
    """A GT annotation of unoccluded, untruncated cars (2D boxes 50 px tall: every difficulty counts them)."""
    bbox = np.array([[100.0 * i, 100.0, 100.0 * i + 60, 150.0] for i in range(len(boxes))]).reshape(-1, 4)
    return gt_to_kitti_anno(torch.tensor(boxes, dtype=torch.float64).reshape(-1, 7), ["Car"] * len(boxes), bbox)


def detections(gt: dict[str, np.ndarray], rows: list[int], scores: list[float], shift: list[float]) -> dict[str, np.ndarray]:
    """Detections copied from GT rows, moved sideways by ``shift`` metres (camera x), with ``scores``."""
    det = {k: v[rows].copy() for k, v in gt.items()}
    det["location"][:, 0] += np.asarray(shift)
    return {**det, "score": np.asarray(scores, dtype=np.float64)}


def test_ignoring_cars_equals_removing_them_and_their_detections():
    cars = [[10.0, 0.0, -0.8, 4.0, 1.8, 1.5, 0.0], [20.0, 5.0, -0.8, 4.0, 1.8, 1.5, 0.3],
            [30.0, -5.0, -0.8, 4.0, 1.8, 1.5, 0.0], [40.0, 8.0, -0.8, 4.0, 1.8, 1.5, 0.0]]
    gt = frame(cars)
    # on car 0 (exact), car 1 (exact: on an ignored car), car 2 (0.6 m off), and a false positive 10 m beside car 3
    dt = detections(gt, [0, 1, 2, 3], [0.9, 0.8, 0.6, 0.7], [0.0, 0.0, 0.6, 10.0])
    keep = np.array([True, False, True, True])
    subset = evaluate([D.only(gt, keep)], [dt])
    gt_kept = {k: v[keep] for k, v in gt.items()}
    dt_kept = {k: v[[0, 2, 3]] for k, v in dt.items()}  # without the detection on the ignored car
    assert subset == evaluate([gt_kept], [dt_kept])
    assert subset != evaluate([gt], [dt])  # the ignored car and its detection did count before
    assert counted_gt([D.only(gt, keep)])["moderate"] == 3
    assert D.only(gt, keep)["name"].tolist() == ["Car", "Van", "Car", "Car"] and gt["name"].tolist() == ["Car"] * 4
