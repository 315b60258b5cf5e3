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


def test_the_printed_report_reads_back():
    report = "\n".join([
        "200 test frames, 1 curtains, detector x.ckpt, loop of +experiment=synthetic_3curtains (utility entropy, calibration None)",
        f"{'planner':<28}{'returns/curtain':>16}{'on GT cars':>12}{'cars w/ LiDAR pt':>18}{'cars w/ curtain pt':>20}"
        f"{'of those w/o LiDAR pt':>23}{'(reached/cars)':>16}",
        f"{'frontoparallel_uncertainty':<28}{1124:>16.0f}{0.032:>12.1%}{0.428:>18.1%}{0.189:>20.1%}{0.079:>23.1%}{'42/530':>16}",
        "", "3D AP@0.5 moderate, R11 / R40, after 0..1 curtains, ...",
        f"{'planner':<28}{'cars':>8}{'moderate':>10}{'k=0':>14}{'k=1':>14}",
        f"{'frontoparallel_uncertainty':<28}{'missed':>8}{208:>10}" + "".join(f"{a:>8.1f} /{b:>5.1f}" for a, b in [(0.0, 0.0), (5.4, 1.3)]),
        f"{'frontoparallel_uncertainty':<28}{'far':>8}{98:>10}" + "".join(f"{a:>8.1f} /{b:>5.1f}" for a, b in [(41.3, 39.6), (43.8, 44.0)]),
    ])
    reached, ap = D.read_report(report)
    assert reached == {"frontoparallel_uncertainty": 7.9}
    assert ap == {("frontoparallel_uncertainty", "missed"): (208, [(0.0, 0.0), (5.4, 1.3)]),
                  ("frontoparallel_uncertainty", "far"): (98, [(41.3, 39.6), (43.8, 44.0)])}


def test_car_subsets_split_by_sight_distance_and_heading():
    # headings 0, 10, 30, 90, 170 and -160 degrees; distances 10, 20, 40, 25, 50, 29.9 m
    deg = torch.tensor([0.0, 10.0, 30.0, 90.0, 170.0, -160.0])
    xy = torch.tensor([[10.0, 0.0], [12.0, 16.0], [40.0, 0.0], [15.0, -20.0], [30.0, 40.0], [29.9, 0.0]])
    boxes = torch.cat([xy, torch.full((6, 4), 1.0), torch.deg2rad(deg)[:, None]], dim=1)
    seen = torch.tensor([True, False, True, True, False, False])
    s = D.car_subsets(boxes, seen, near_m=30.0, aligned_deg=22.5)
    assert list(s) == list(D.SUBSETS) and bool(s["all"].all())
    assert s["seen"].tolist() == seen.tolist() and s["missed"].tolist() == (~seen).tolist()
    assert s["near"].tolist() == [True, True, False, True, False, True]
    assert s["aligned"].tolist() == [True, True, False, False, True, True]  # 170 and -160 deg: 10 and 20 from reverse
    assert s["oblique"].tolist() == [False, False, True, True, False, False]


def test_a_ground_truth_planner_can_be_shown_only_the_cars_the_single_beam_saw():
    """--oracle-cars: the cars with a first-look point in their box (grown by 0.3 m) stay cars for the planner, the
    other cars become DontCare (not targets, not neutral), other classes are kept, and the true scenes are untouched."""
    from lc_active.data.scene import Scene, collate_scenes
    from lc_active.geometry.camera import PinholeCamera
    from lc_active.planning.oracle import OraclePlanner

    boxes = torch.tensor([[10.0, 0.0, -0.8, 4.0, 1.8, 1.5, 0.0], [20.0, 5.0, -0.8, 4.0, 1.8, 1.5, 0.0],
                          [30.0, -5.0, -0.8, 4.0, 1.8, 1.5, 0.0], [40.0, 0.0, -0.8, 4.0, 1.8, 1.5, 0.0]])
    names = ["Car", "Car", "Car", "Van"]
    scene = Scene(depth=torch.full((4, 6), 50.0), camera=PinholeCamera(6, 4, 3.0, 3.0, 3.0, 2.0), boxes=boxes, names=names,
                  bbox2d=torch.zeros(4, 4), truncated=torch.zeros(4), occluded=torch.zeros(4, dtype=torch.long),
                  alpha=torch.zeros(4), frame_id="f")
    scenes = collate_scenes([scene])
    # one point on car 0, one 0.2 m beside car 2's side (inside the 0.3 m margin), one on nothing
    points = torch.tensor([[0, 10.5, 0.2, -0.8, 1.0], [0, 30.0, -5.0 + 0.9 + 0.2, -0.8, 1.0], [0, 60.0, 0.0, -0.8, 1.0]])
    seen = D.seen_by(points, scenes)
    assert seen[0].tolist() == [True, False, True, False]
    shown = D.keep_cars(scenes, seen)
    assert shown.names[0] == ["Car", "DontCare", "Car", "Van"] and scenes.names[0] == names
    assert torch.equal(OraclePlanner.gt_boxes(shown, 0, ("Car",)), boxes[[0, 2]].double())
    assert D.keep_cars(scenes, [~k for k in seen]).names[0] == ["DontCare", "Car", "DontCare", "Van"]
