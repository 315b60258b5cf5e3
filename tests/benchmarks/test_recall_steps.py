"""benchmarks/recall_steps.py: the split of an AP gain into precision at shared recalls and recall reached first,
against hand-worked curves, and end to end on exported KITTI label folders."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "benchmarks"))
from recall_steps import AP11_POINTS, R40_POINTS, recall_reached, split_gain  # noqa: E402

from lc_active.evaluation.kitti_labels import write_label_folder  # noqa: E402


def test_a_new_recall_tenth_is_new_and_a_higher_precision_is_shared():
    before = np.r_[np.full(17, 0.8), np.zeros(24)]  # reaches recall 0.4 (point 16)
    after = np.r_[np.full(21, 0.9), np.zeros(20)]  # reaches 0.5 (point 20), higher precision
    assert recall_reached(before) == 0.4 and recall_reached(after) == 0.5 and recall_reached(np.zeros(41)) == 0.0
    shared, new = split_gain(before, after, AP11_POINTS)
    assert shared == pytest.approx(5 * 0.1 / 11 * 100)  # points 0, 4, ..., 16: +0.1 each
    assert new == pytest.approx(0.9 / 11 * 100)  # point 20 reached first: 8.18 points of AP11
    shared40, new40 = split_gain(before, after, R40_POINTS)
    assert shared40 == pytest.approx(16 * 0.1 / 40 * 100) and new40 == pytest.approx(4 * 0.9 / 40 * 100)
    # the other way round, the recall lost counts as a negative new part; the parts add up to the AP change
    shared, new = split_gain(after, before, AP11_POINTS)
    assert new == pytest.approx(-0.9 / 11 * 100)
    assert shared + new == pytest.approx((before[AP11_POINTS] - after[AP11_POINTS]).sum() / 11 * 100)


def car_anno(z_values, scores=None):
    n = len(z_values)
    anno = {"name": np.array(["Car"] * n), "truncated": np.zeros(n), "occluded": np.zeros(n),
            "alpha": np.full(n, -np.pi / 2), "bbox": np.tile([500.0, 100.0, 580.0, 160.0], (n, 1)),
            "dimensions": np.tile([3.9, 1.5, 1.6], (n, 1)),
            "location": np.array([[0.0, 1.6, z] for z in z_values]).reshape(n, 3), "rotation_y": np.full(n, -np.pi / 2)}
    if scores is not None:
        anno["score"] = np.asarray(scores, float)
    return anno


def test_end_to_end_one_more_car_found_is_a_new_recall_tenth(tmp_path):
    # 80 frames of one car each; k0 finds 38 of them (recall 0.475 -> AP11 5/11), k1 finds 39 (point 20 reached:
    # AP11 6/11, the +9.09 all "new"; R40 +2.5: point 20, also new)
    root = tmp_path / "run" / "sweep_test_kitti"
    names = [f"{i:06d}" for i in range(80)]
    write_label_folder(root / "gt", names, [car_anno([10.0 + f / 4]) for f in range(80)])
    for k, found in enumerate((38, 39)):
        write_label_folder(root / f"k{k}", names, [car_anno([10.0 + f / 4] if f < found else [], [0.9 - 0.001 * f]
                                                            if f < found else []) for f in range(80)])
    out = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "recall_steps.py"), str(tmp_path / "run"),
                          str(tmp_path / "run")], capture_output=True, text=True, check=True).stdout  # twice: the means
    rows = [line.split() for line in out.splitlines() if line.strip()[:2] in ("0 ", "1 ")]
    assert rows[0][:4] == ["0", "45.5", "47.5", "0.475"]
    assert rows[1][:4] == ["1", "54.5", "50.0", "0.500"]
    assert rows[1][-8:] == ["+9.1", "=", "+0.0", "+9.1", "+2.5", "=", "+0.0", "+2.5"]
    assert "recall reached after k = 0..1: 0.475 / 0.500" in out
    assert "1 curtains over 0, AP11: +9.1 = shared +0.0 + new +9.1  (new per folder: +9.1 +9.1)" in out
    assert "over 1," not in out  # with one curtain there is no "last over 1"
    missing = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "recall_steps.py"), str(tmp_path / "none")],
                             capture_output=True, text=True)
    assert missing.returncode != 0 and "export_kitti=true" in missing.stderr
