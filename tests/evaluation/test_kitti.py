"""KITTI-protocol evaluation: hand-worked PR curves, the protocol's rules, converters, bad input, and a
cross-check against a plain-loop port of the reference ``kitti_object_eval_python`` with shapely overlaps."""

import math

import numpy as np
import pytest
import torch
from shapely.geometry import Polygon

from lc_active.evaluation.kitti import (
    detections_to_kitti_anno,
    detections_to_kitti_annos,
    evaluate,
    format_table,
    gt_to_kitti_anno,
    precision_curve,
    project_boxes_to_image,
)
from lc_active.geometry.camera import PinholeCamera
from lc_active.geometry.frames import kitti_to_ego_boxes

CAM = PinholeCamera(1242, 375, 721.5, 721.5, 609.6, 172.9)  # KITTI-like intrinsics


def anno(objects, score=None):
    """Annotation dict from a list of (name, bbox, location, rotation_y[, occluded, truncated]) tuples;
    every 3D box is 3.9 x 1.5 x 1.6 m (l, h, w: the in-memory order), alpha = rotation_y."""
    n = len(objects)
    out = {
        "name": np.array([o[0] for o in objects], dtype=str),
        "bbox": np.array([o[1] for o in objects], dtype=float).reshape(n, 4),
        "location": np.array([o[2] for o in objects], dtype=float).reshape(n, 3),
        "rotation_y": np.array([o[3] for o in objects], dtype=float),
        "dimensions": np.tile([3.9, 1.5, 1.6], (n, 1)),
        "occluded": np.array([o[4] if len(o) > 4 else 0 for o in objects], dtype=float),
        "truncated": np.array([o[5] if len(o) > 5 else 0.0 for o in objects], dtype=float),
    }
    out["alpha"] = out["rotation_y"].copy()
    if score is not None:
        out["score"] = np.asarray(score, dtype=float)
    return out


def car(x=0.0, z=20.0, u=500.0, height=60.0, name="Car", occluded=0, truncated=0.0):
    """One object with a 2D box of the given height at column u and a 3D box at camera (x, 1.6, z)."""
    return (name, [u, 100.0, u + 80.0, 100.0 + height], [x, 1.6, z], -math.pi / 2, occluded, truncated)


def far_away(i):
    """An object overlapping nothing else, in 2D (its own image row) nor in 3D (its own position)."""
    return car(x=-30.0 + i, z=60.0, u=1100.0, height=50.0)


def with_scores(objects, scores):
    return anno(objects, scores)


def empty_anno(with_score=True):
    return anno([], [] if with_score else None)


def test_gt_against_itself_is_100_everywhere():
    frames = []
    for f in range(45):  # >= 40 valid GTs per difficulty (see the next test)
        objs = [
            car(x=-6.0, z=15.0 + f / 4, u=100.0, height=70.0),  # easy
            car(x=0.0, z=30.0, u=400.0, height=30.0, occluded=1, truncated=0.2),  # moderate
            car(x=6.0, z=45.0, u=700.0, height=27.0, occluded=2, truncated=0.45),  # hard
            car(x=3.0, z=25.0, u=900.0, height=50.0, name="Van"),
            car(x=-3.0, z=8.0, u=300.0, height=90.0, name="Pedestrian"),
            ("DontCare", [1000.0, 0.0, 1100.0, 40.0], [-1000.0] * 3, -10.0),
        ]
        frames.append(anno(objs))
    frames.append(empty_anno(with_score=False))  # a frame without any object
    dets = []
    for g in frames:
        keep = g["name"] != "DontCare"
        dets.append({**{k: v[keep] for k, v in g.items()}, "score": np.linspace(0.9, 0.5, int(keep.sum()))})
    res = evaluate(frames, dets)
    assert len(res) == 2 * 3 * 2 + 2 * 2 * 3 * 2  # (bbox, aos) @0.7 + (bev, 3d) @0.7, 0.5; 3 difficulties; R11, R40
    assert all(v == pytest.approx(100.0) for v in res.values()), {k: v for k, v in res.items() if v != 100.0}


def test_no_detection_at_all_gives_zero_everywhere_with_the_same_keys():
    """A curtain sweep step may end with no detection in any frame: its results must hold the same keys (AOS
    included, 0 like AP), or the sweep's table would lose columns (or fail) at that step."""
    frames = [anno([car(x=0.0, z=20.0 + f, u=500.0, height=60.0)]) for f in range(3)]
    some = evaluate(frames, [{**g, "score": np.array([0.9])} for g in frames])
    none = evaluate(frames, [empty_anno() for _ in frames])
    assert none.keys() == some.keys() and any(k.startswith("aos/") for k in none)
    assert all(v == 0.0 for v in none.values())


def test_fewer_than_40_gts_cap_the_ap_as_in_the_reference():
    # The reference indexes the 41 precision samples by threshold count, not by recall: with 12 GTs found
    # perfectly, get_thresholds keeps all 12 TP scores, P = 1 at points 0..11 and 0 at 12..40:
    # AP11 = 3 / 11 (points 0, 4, 8) = 27.27%, AP_R40 = 11 / 40 = 27.5%.
    frames = [anno([car(z=10.0 + f)]) for f in range(12)]
    res = evaluate(frames, [{**g, "score": np.full(1, 0.9)} for g in frames])
    assert res["3d/moderate/iou0.7/R11"] == pytest.approx(3 / 11 * 100)
    assert res["3d/moderate/iou0.7/R40"] == pytest.approx(27.5)


def hand_worked_case():
    """80 frames with one easy Car each. Detections by descending score: 40 TPs, 40 FPs, 20 TPs; 20 cars
    are missed."""
    gts, dets = [], []
    for f in range(80):
        gt = car(z=10.0 + f / 4)
        objs, scores = [], []
        if f < 40:
            objs, scores = [gt], [0.99 - 0.001 * f]
        elif f < 60:
            objs, scores = [gt], [0.2 - 0.001 * f]
        if f < 40:
            objs.append(far_away(f))
            scores.append(0.5 - 0.001 * f)
        gts.append(anno([gt]))
        dets.append(with_scores(objs, scores))
    return gts, dets


def test_hand_worked_precision_recall_gives_known_ap11_and_ap_r40():
    # 80 valid GTs, 60 TPs (true-positive scores t_0 > ... > t_59). Threshold selection (get_thresholds):
    # the k-th threshold is the first TP i whose next recall (i + 2) / 80 is not closer to k / 40 than its own
    # recall (i + 1) / 80, i.e. i = 0, 1, 3, 5, ..., 59 -> 31 thresholds, threshold k >= 1 at recall
    # 2k / 80 = k / 40 exactly (a sample point).
    # Precision at threshold k (TP index i = 2k - 1):
    #   k <= 20 (i <= 39): only the first 40 TPs score above it: P = 1.
    #   k = 21..30 (i = 41..59): 40 TPs + 40 FPs + (i - 39) TPs: P = (i + 1) / (i + 41) = k / (k + 20),
    #   rising from 21/41 to 30/50; interpolation (max over higher recall) makes all of them 30/50 = 0.6.
    #   k = 31..40: no threshold, P = 0.
    # AP11 = (points 0, 4, ..., 40) / 11 = (6 x 1 [k = 0..20] + 2 x 0.6 [k = 24, 28]) / 11 = 7.2 / 11 = 65.4545%
    # AP_R40 = (points 1..40) / 40 = (20 x 1 + 10 x 0.6) / 40 = 26 / 40 = 65.0%
    res = evaluate(*hand_worked_case())
    for metric in ("bbox", "bev", "3d", "aos"):  # aos: all TP orientations exact, so AOS = AP
        for diff in ("easy", "moderate", "hard"):
            for thr in ((0.7,) if metric in ("bbox", "aos") else (0.7, 0.5)):
                assert res[f"{metric}/{diff}/iou{thr}/R11"] == pytest.approx(7.2 / 11 * 100)
                assert res[f"{metric}/{diff}/iou{thr}/R40"] == pytest.approx(65.0)



def test_precision_curve_is_the_hand_worked_curve():
    # the curve of the hand-worked case above: P = 1 at points 0..20, 0.6 at 21..30, 0 at 31..40
    curve = precision_curve(*hand_worked_case(), metric="3d", difficulty="easy", iou=0.7)
    np.testing.assert_allclose(curve, np.r_[np.ones(21), np.full(10, 0.6), np.zeros(10)])


def test_one_more_car_found_moves_ap11_by_a_whole_recall_point():
    # 80 cars, the first n found perfectly, no false positive. 38 found (recall 0.475): thresholds k = 0..19,
    # AP11 = 5 / 11 (points 0, 4, ..., 16); 39 found (0.4875): the last TP takes point 20 (recall 0.5), so AP11 =
    # 6 / 11: one car more is +9.09 points of AP11 and +2.5 of AP_R40 (points 1..19 -> 1..20).
    gts = [anno([car(z=10.0 + f / 4)]) for f in range(80)]
    def found(n):
        return [with_scores([car(z=10.0 + f / 4)], [0.9 - 0.001 * f]) if f < n else empty_anno() for f in range(80)]
    r38, r39 = evaluate(gts, found(38)), evaluate(gts, found(39))
    assert r38["3d/moderate/iou0.7/R11"] == pytest.approx(5 / 11 * 100)
    assert r39["3d/moderate/iou0.7/R11"] == pytest.approx(6 / 11 * 100)
    assert r39["3d/moderate/iou0.7/R40"] - r38["3d/moderate/iou0.7/R40"] == pytest.approx(2.5)
    np.testing.assert_allclose(precision_curve(gts, found(39), iou=0.7), np.r_[np.ones(21), np.zeros(20)])


@pytest.mark.parametrize("seed", [0, 1])
def test_precision_curve_sums_to_evaluates_aps(seed):
    gts, dts = random_scene(np.random.default_rng(seed), 30)
    res = evaluate(gts, dts)
    for metric, thresholds in (("bbox", (0.7,)), ("bev", (0.7, 0.5)), ("3d", (0.7, 0.5))):
        for thr in thresholds:
            for diff in ("easy", "moderate", "hard"):
                curve = precision_curve(gts, dts, metric=metric, difficulty=diff, iou=thr)
                assert curve.shape == (41,) and (np.diff(curve) <= 0).all()  # interpolated: never rises
                assert curve[0::4].sum() / 11 * 100 == pytest.approx(res[f"{metric}/{diff}/iou{thr}/R11"], abs=1e-9)
                assert curve[1:].sum() / 40 * 100 == pytest.approx(res[f"{metric}/{diff}/iou{thr}/R40"], abs=1e-9)


def test_precision_curve_rejects_unknown_settings():
    gts, dts = hand_worked_case()
    for kwargs, word in (({"metric": "aos"}, "metric"), ({"iou": 0.6}, "iou 0.6"), ({"cls": "Truck"}, "class")):
        with pytest.raises(ValueError, match=word):
            precision_curve(gts, dts, **kwargs)

def lhw_case():
    """80 frames, one easy Car each, l, h, w = 4.0, 1.5, 2.0 m (all different), heading along camera z
    (rotation_y = -pi/2, so the length runs along z), bottom centre at camera (0, 1.6, 20). 2D boxes exact.

    Frames 0-39 (scores 0.9 - f/1000): the detection is shifted 1.0 m along z (its length): BEV overlap
    3 x 2 = 6 m^2 of a union 8 + 8 - 6 = 10: BEV = 3D IoU = 0.6.
    Frames 40-79 (scores 0.5 - f/1000, all below the first group's): shifted 0.3 m along camera y (down):
    same footprint (BEV IoU 1), height overlap 1.2 of 1.5 m: 3D IoU = 9.6 / (12 + 12 - 9.6) = 2/3.
    """
    gts, dets = [], []
    for f in range(80):
        g = car(z=20.0)
        shift = np.array([0.0, 0.0, 1.0]) if f < 40 else np.array([0.0, 0.3, 0.0])
        d = (g[0], g[1], list(np.array(g[2]) + shift), g[3])
        gt, dt = anno([g]), with_scores([d], [(0.9 if f < 40 else 0.5) - f / 1000])
        gt["dimensions"] = dt["dimensions"] = np.array([[4.0, 1.5, 2.0]])
        gts.append(gt)
        dets.append(dt)
    return gts, dets


def test_dimensions_are_read_as_l_h_w():
    gts, dets = lhw_case()
    res = evaluate(gts, dets)
    # Where every detection is a TP: 100. Where only the second group is (IoU 0.6 < 0.7 for the first,
    # 2/3 < 0.7 for both in 3D): 80 valid GTs, the 40 TPs rank below 40 FPs. Thresholds at TP i = 0, 1, 3,
    # ..., 39 (k = 0..20, recall k / 40); precision 2k / (40 + 2k) rises to 0.5 at k = 20, so interpolation
    # makes points 0..20 all 0.5 and the rest 0: AP11 = 6 x 0.5 / 11 = 27.27, AP_R40 = 20 x 0.5 / 40 = 25.
    expected = {"bev/easy/iou0.5": (100.0, 100.0), "3d/easy/iou0.5": (100.0, 100.0),
                "bev/easy/iou0.7": (3 / 11 * 100, 25.0), "3d/easy/iou0.7": (0.0, 0.0)}
    for key, (r11, r40) in expected.items():
        assert res[f"{key}/R11"] == pytest.approx(r11) and res[f"{key}/R40"] == pytest.approx(r40), key
    # The same dicts in the label-file order (h, w, l) describe other boxes (h = 4, w = 1.5, l = 2): the
    # first group's BEV IoU drops to 1 x 1.5 / (3 + 3 - 1.5) = 1/3 (an FP everywhere) and the second's 3D
    # IoU rises to 3.7 / 4.3 = 0.86 (a TP at 0.7): every metric above becomes 27.27 / 25.
    for g, d in zip(gts, dets):
        g["dimensions"], d["dimensions"] = g["dimensions"][:, [1, 2, 0]], d["dimensions"][:, [1, 2, 0]]
    wrong = evaluate(gts, dets)
    for key in expected:
        assert wrong[f"{key}/R11"] == pytest.approx(3 / 11 * 100) and wrong[f"{key}/R40"] == pytest.approx(25.0), key


def test_aos_counts_orientation_error():
    # Same case with every TP detection turned by 90 degrees in alpha: similarity (1 + cos(pi/2)) / 2 = 0.5,
    # so AOS is half of the 2D AP (the maximum over higher recalls commutes with the factor 0.5).
    gts, dets = hand_worked_case()
    for d, g in zip(dets, gts):
        is_tp = (d["bbox"][:, 0] == g["bbox"][0, 0]) & (d["bbox"][:, 1] == g["bbox"][0, 1])
        d["alpha"] = np.where(is_tp, d["alpha"] + math.pi / 2, d["alpha"])
    res = evaluate(gts, dets)
    assert res["aos/moderate/iou0.7/R11"] == pytest.approx(0.5 * res["bbox/moderate/iou0.7/R11"])
    assert res["aos/moderate/iou0.7/R40"] == pytest.approx(32.5)


def neutral_case(second_name):
    """80 frames, each: a Car detected with score 0.5 + f/1000 and a `second_name` object detected with a
    higher score 0.9 + f/1000."""
    gts, dets = [], []
    for f in range(80):
        c, other = car(x=-4.0, z=20.0 + f / 4, u=100.0), car(x=4.0, z=20.0 + f / 4, u=600.0, name=second_name)
        gts.append(anno([c, other]))
        dets.append(with_scores([c, (("Car",) + other[1:])], [0.5 + f / 1000, 0.9 + f / 1000]))
    return gts, dets


def test_van_is_neutral_for_car():
    res = evaluate(*neutral_case("Van"))
    assert all(v == pytest.approx(100.0) for v in res.values())
    # Truck is not neutral: the 80 detections on trucks are FPs above every Car TP. At the threshold of the
    # (i+1)-th TP: P = (i + 1) / (i + 81), largest at i = 79: 80 / 160 = 0.5, and interpolation makes every
    # point 0.5, so AP11 = AP_R40 = 50.
    res = evaluate(*neutral_case("Truck"))
    assert all(v == pytest.approx(50.0) for v in res.values())


def test_person_sitting_is_neutral_for_pedestrian_only():
    gts, dets = neutral_case("Person_sitting")
    for g, d in zip(gts, dets):
        g["name"], d["name"] = np.array(["Pedestrian", "Person_sitting"]), np.array(["Pedestrian"] * 2)
    assert evaluate(gts, dets, classes=("Pedestrian",))["3d/moderate/iou0.5/R11"] == pytest.approx(100.0)
    for g in gts:
        g["name"] = np.array(["Pedestrian", "Van"])  # Van is not neutral for pedestrians
    assert evaluate(gts, dets, classes=("Pedestrian",))["3d/moderate/iou0.5/R11"] == pytest.approx(50.0)


def test_dontcare_suppresses_false_positives_in_2d_only():
    res = evaluate(*neutral_case("DontCare"))
    for diff in ("easy", "moderate", "hard"):
        assert res[f"bbox/{diff}/iou0.7/R11"] == pytest.approx(100.0)
        assert res[f"bev/{diff}/iou0.5/R11"] == pytest.approx(50.0)
        assert res[f"3d/{diff}/iou0.7/R40"] == pytest.approx(50.0)


def test_difficulty_rules_change_the_result():
    # 80 frames: a detected easy car and an undetected car that fails "easy" by occlusion (frames 0-39), by
    # truncation (40-59) or by 2D height (60-79: 30 px <= 40 but > 25).
    gts, dets = [], []
    for f in range(80):
        c = car(x=-4.0, z=20.0 + f / 4, u=100.0)
        if f < 40:
            missed = car(x=4.0, z=20.0, u=600.0, occluded=1)
        elif f < 60:
            missed = car(x=4.0, z=20.0, u=600.0, truncated=0.25)
        else:
            missed = car(x=4.0, z=20.0, u=600.0, height=30.0)
        gts.append(anno([c, missed]))
        dets.append(with_scores([c], [0.5 + f / 1000]))
    res = evaluate(gts, dets)
    # easy: the second cars are ignored, all 80 valid cars found: 100
    assert res["3d/easy/iou0.7/R11"] == pytest.approx(100.0)
    # moderate: 160 valid cars, 80 TPs with precision 1 -> thresholds at i = 0, 3, 7, ..., 79 (k = 0..20, one per
    # 1/40 of recall up to recall 1/2), P = 1 at points 0..20 and 0 after:
    # AP11 = 6 / 11 = 54.5454%, AP_R40 = 20 / 40 = 50%
    assert res["3d/moderate/iou0.7/R11"] == pytest.approx(6 / 11 * 100)
    assert res["3d/moderate/iou0.7/R40"] == pytest.approx(50.0)
    assert res["bbox/hard/iou0.7/R40"] == pytest.approx(50.0)


def test_a_detection_shared_by_two_gts_goes_to_the_first_gt_in_label_order():
    # Per frame, 2D boxes on one image row: GT A = x 100..200, GT B = 110..210; detection d1 = 108..208
    # (score 0.9 - f/1000) has IoU 92/108 = 0.85 with A and 98/102 = 0.96 with B; d2 = 120..220 (score
    # 0.8 - f/1000) has IoU 90/110 = 0.82 with B but only 80/120 = 0.67 < 0.7 with A.
    # Label order A, B: A takes d1 (its only candidate), B takes d2: all 80 GTs found, P = 1: AP 100.
    row = [100.0, 160.0]
    a = ("Car", [100.0, row[0], 200.0, row[1]], [0.0, 1.6, 20.0], 0.0)
    b = ("Car", [110.0, row[0], 210.0, row[1]], [1.0, 1.6, 20.0], 0.0)
    d1 = ("Car", [108.0, row[0], 208.0, row[1]], [0.5, 1.6, 20.0], 0.0)
    d2 = ("Car", [120.0, row[0], 220.0, row[1]], [1.0, 1.6, 20.0], 0.0)
    dets = [with_scores([d1, d2], [0.9 - f / 1000, 0.8 - f / 1000]) for f in range(40)]
    assert evaluate([anno([a, b]) for _ in range(40)], dets)["bbox/moderate/iou0.7/R40"] == pytest.approx(100.0)
    # Label order B, A: B takes d1 (highest score, then largest IoU), A has no candidate left, d2 is an FP.
    # 80 GTs, 40 TPs whose scores (>= 0.861) all beat the FPs' (<= 0.8): thresholds at TP i = 0, 1, 3, ..., 39
    # (k = 0..20, recall k / 40), P = 1 there and 0 beyond recall 1/2: AP_R40 = 20 / 40 = 50, AP11 = 6 / 11
    res = evaluate([anno([b, a]) for _ in range(40)], dets)
    assert res["bbox/moderate/iou0.7/R40"] == pytest.approx(50.0)
    assert res["bbox/moderate/iou0.7/R11"] == pytest.approx(6 / 11 * 100)


def test_low_detections_are_ignored_not_false_positives():
    gts, dets = hand_worked_case()
    for d in dets:  # the FP detections get 2D height 30 px (> 25 but < 40): ignored only at easy difficulty
        fp = d["bbox"][:, 0] == 1100.0
        d["bbox"][fp, 3] = d["bbox"][fp, 1] + 30.0
    res = evaluate(gts, dets)
    # easy: without FPs, precision is 1 up to recall 60/80 = 3/4 (points 0..30): AP11 = 8/11, AP_R40 = 30/40
    assert res["3d/easy/iou0.7/R11"] == pytest.approx(8 / 11 * 100)
    assert res["3d/easy/iou0.7/R40"] == pytest.approx(75.0)
    assert res["3d/moderate/iou0.7/R40"] == pytest.approx(65.0)  # the hand-worked case unchanged


def test_unsorted_scores_and_detection_order_do_not_matter():
    gts, dets = hand_worked_case()
    rng = np.random.default_rng(0)
    shuffled = []
    for d in dets:
        p = rng.permutation(len(d["name"]))
        shuffled.append({k: v[p] for k, v in d.items()})
    assert evaluate(gts, shuffled) == evaluate(gts, dets)


def test_empty_frames():
    gts, dets = hand_worked_case()
    res = evaluate(gts + [empty_anno(False)] * 5, dets + [empty_anno()] * 5)
    assert res == evaluate(gts, dets)
    # no GT at all: AP 0 (as the reference code); no detections at all: AP 0
    no_gt = evaluate([empty_anno(False)] * 3, dets[:3])
    assert set(no_gt.values()) == {0.0}
    assert set(evaluate(gts, [empty_anno()] * len(gts)).values()) == {0.0}


def test_zero_size_detections_overlap_nothing():
    gts, dets = hand_worked_case()
    for d in dets:
        d["dimensions"] = np.zeros_like(d["dimensions"])
    res = evaluate(gts, dets)
    assert res["3d/moderate/iou0.5/R11"] == 0.0 and res["bev/moderate/iou0.5/R40"] == 0.0
    assert res["bbox/moderate/iou0.7/R40"] == pytest.approx(65.0)  # 2D boxes are untouched


def test_bad_input_raises_clear_errors():
    gts, dets = hand_worked_case()
    with pytest.raises(ValueError, match="80 GT frames but 79 detection frames"):
        evaluate(gts, dets[:-1])
    bad = [dict(d) for d in dets]
    del bad[3]["score"]
    with pytest.raises(ValueError, match=r"dt_annos\[3\] lacks key\(s\) \['score'\]"):
        evaluate(gts, bad)
    bad = [dict(d) for d in dets]
    bad[2]["location"] = bad[2]["location"].copy()
    bad[2]["location"][0, 0] = np.nan
    with pytest.raises(ValueError, match=r"dt_annos\[2\]\['location'\] contains NaN"):
        evaluate(gts, bad)
    bad = [dict(g) for g in gts]
    bad[1]["bbox"] = bad[1]["bbox"][:, :3]
    with pytest.raises(ValueError, match=r"gt_annos\[1\]\['bbox'\] has shape \(1, 3\)"):
        evaluate(bad, dets)
    with pytest.raises(ValueError, match="unknown class"):
        evaluate(gts, dets, classes=("Truck",))
    with pytest.raises(ValueError, match="list of per-frame"):
        evaluate(gts[0], dets[0])


def test_multiple_classes_prefix_keys():
    gts, dets = hand_worked_case()
    res = evaluate(gts, dets, classes=("Car", "Pedestrian"))
    assert res["Car/3d/moderate/iou0.7/R40"] == pytest.approx(65.0)
    assert res["Pedestrian/3d/moderate/iou0.25/R40"] == 0.0


def test_format_table():
    gts, dets = hand_worked_case()
    res = evaluate(gts, dets)
    table = format_table({"step 0": res, "step 1": res})
    lines = table.splitlines()
    assert lines[0] == "|  | 3D AP11 @0.5 | 3D AP11 @0.7 | BEV AP11 @0.5 | BEV AP11 @0.7 |"
    assert lines[2] == "| step 0 | 65.45 | 65.45 | 65.45 | 65.45 |" and len(lines) == 4
    assert "65.00" in format_table(res, ap="R40")
    with pytest.raises(ValueError, match="difficulty"):
        format_table(res, difficulty="medium")


# ------------------------------------------------------------------------------------------------
# converters


def test_projection_of_a_box_straight_ahead():
    # a 2 m cube centred 10 m ahead: its nearest face at depth 9 m spans +-1 m, so +-fx/9 px around the centre
    box = torch.tensor([[10.0, 0.0, 0.0, 2.0, 2.0, 2.0, 0.0]], dtype=torch.float64)
    bbox, visible = project_boxes_to_image(box, CAM)
    assert visible.tolist() == [True]
    expected = [CAM.cx - CAM.fx / 9, CAM.cy - CAM.fy / 9, CAM.cx + CAM.fx / 9, CAM.cy + CAM.fy / 9]
    np.testing.assert_allclose(bbox[0], expected, atol=1e-9)


def test_projection_clips_and_drops():
    boxes = torch.tensor(
        [
            [-10.0, 0.0, 0.0, 4.0, 2.0, 1.5, 0.0],  # behind the camera
            [0.5, 0.0, 0.0, 4.0, 2.0, 1.5, 0.0],  # straddles the camera plane: fills the image's centre rows
            [10.0, 30.0, 0.0, 4.0, 2.0, 1.5, 0.0],  # far left, outside the 81 deg field of view
            [10.0, 8.0, 0.0, 4.0, 2.0, 1.5, 0.0],  # cut by the left image border
        ],
        dtype=torch.float64,
    )
    bbox, visible = project_boxes_to_image(boxes, CAM)
    assert visible.tolist() == [False, True, False, True]
    np.testing.assert_array_equal(bbox[0], 0.0)
    np.testing.assert_allclose(bbox[1], [0.0, 0.0, CAM.width, CAM.height])
    assert bbox[3][0] == 0.0 and 0 < bbox[3][2] < CAM.cx
    anno_ = detections_to_kitti_anno(boxes, torch.tensor([0.1, 0.2, 0.3, 0.4]), CAM)
    np.testing.assert_allclose(anno_["score"], [0.2, 0.4])
    assert anno_["bbox"].shape == (2, 4) and (anno_["truncated"] == 0).all()


def test_converters_round_trip_and_alpha():
    # heading along ego +x (rotation_y = -pi/2): seen straight ahead, alpha = rotation_y;
    # the same car 45 deg to the right (camera x = z): alpha = rotation_y - pi/4
    boxes = torch.tensor(
        [[20.0, 0.0, -0.8, 3.9, 1.6, 1.5, 0.0], [20.0, -20.0, -0.8, 3.9, 1.6, 1.5, 0.0]], dtype=torch.float64
    )
    gt = gt_to_kitti_anno(boxes, ["Car", "Car"], camera=CAM)
    np.testing.assert_allclose(gt["alpha"], [-math.pi / 2, -3 * math.pi / 4], atol=1e-12)
    np.testing.assert_allclose(gt["dimensions"][0], [3.9, 1.5, 1.6])  # l, h, w
    hwl = torch.from_numpy(gt["dimensions"][:, [1, 2, 0]].copy())  # the label-file order kitti_to_ego_boxes takes
    back = kitti_to_ego_boxes(torch.from_numpy(gt["location"]), hwl, torch.from_numpy(gt["rotation_y"]))
    torch.testing.assert_close(back, boxes)
    dt = detections_to_kitti_anno(boxes.float(), torch.tensor([0.9, 0.8]), CAM)
    np.testing.assert_allclose(dt["bbox"], gt["bbox"], atol=1e-3)
    res = evaluate([gt] * 50, [dt] * 50)
    assert all(v == pytest.approx(100.0) for v in res.values())


def test_batched_conversion_equals_per_frame():
    g = torch.Generator().manual_seed(0)
    scale, shift = torch.tensor([60, 40, 2, 4, 2, 2, 6]), torch.tensor([5, 20, 1, 0, 0, 0, 3])
    frames = [torch.rand(n, 7, generator=g) * scale - shift for n in (5, 0, 8)]
    scores = [torch.rand(len(b), generator=g) for b in frames]
    batched = detections_to_kitti_annos(frames, scores, CAM)
    assert [len(a["name"]) for a in batched][1] == 0
    for a, b, sc in zip(batched, frames, scores):
        single = detections_to_kitti_anno(b, sc, CAM)
        assert a.keys() == single.keys()
        for k in a:
            np.testing.assert_array_equal(a[k], single[k])
    with pytest.raises(ValueError, match="3 frames but scores for 2"):
        detections_to_kitti_annos(frames, scores[:2], CAM)


def test_converter_bad_input():
    boxes = torch.zeros(2, 7)
    with pytest.raises(ValueError, match=r"\(N, 7\)"):
        detections_to_kitti_anno(torch.zeros(2, 6), torch.zeros(2), CAM)
    with pytest.raises(ValueError, match="one per box"):
        detections_to_kitti_anno(boxes, torch.zeros(3), CAM)
    with pytest.raises(ValueError, match="NaN"):
        detections_to_kitti_anno(torch.full((1, 7), float("nan")), torch.zeros(1), CAM)
    with pytest.raises(ValueError, match="2 names"):
        gt_to_kitti_anno(boxes[:1], ["Car", "Car"], camera=CAM)
    with pytest.raises(ValueError, match="camera"):
        gt_to_kitti_anno(boxes, ["Car", "Car"])


# ------------------------------------------------------------------------------------------------
# cross-check against a plain-loop port of the reference evaluator (kitti_object_eval_python)

MIN_HEIGHT, MAX_OCCLUSION, MAX_TRUNCATION = [40, 25, 25], [0, 1, 2], [0.15, 0.3, 0.5]


def ref_clean_data(gt, dt, cls, difficulty):
    ignored_gt, ignored_dt, dc_bboxes, num_valid_gt = [], [], [], 0
    for i in range(len(gt["name"])):
        name, height = gt["name"][i].lower(), gt["bbox"][i, 3] - gt["bbox"][i, 1]
        if name == cls:
            valid_class = 1
        elif (cls == "pedestrian" and name == "person_sitting") or (cls == "car" and name == "van"):
            valid_class = 0
        else:
            valid_class = -1
        ignore = (
            gt["occluded"][i] > MAX_OCCLUSION[difficulty]
            or gt["truncated"][i] > MAX_TRUNCATION[difficulty]
            or height <= MIN_HEIGHT[difficulty]
        )
        if valid_class == 1 and not ignore:
            ignored_gt.append(0)
            num_valid_gt += 1
        elif valid_class == 0 or (ignore and valid_class == 1):
            ignored_gt.append(1)
        else:
            ignored_gt.append(-1)
        if gt["name"][i] == "DontCare":
            dc_bboxes.append(gt["bbox"][i])
    for i in range(len(dt["name"])):
        height = abs(dt["bbox"][i, 3] - dt["bbox"][i, 1])
        if height < MIN_HEIGHT[difficulty]:
            ignored_dt.append(1)
        elif dt["name"][i].lower() == cls:
            ignored_dt.append(0)
        else:
            ignored_dt.append(-1)
    return num_valid_gt, ignored_gt, ignored_dt, dc_bboxes


def ref_image_overlap(boxes, query, criterion):
    out = np.zeros((len(boxes), len(query)))
    for k, q in enumerate(query):
        for n, b in enumerate(boxes):
            iw = min(b[2], q[2]) - max(b[0], q[0])
            ih = min(b[3], q[3]) - max(b[1], q[1])
            if iw > 0 and ih > 0:
                area_b = (b[2] - b[0]) * (b[3] - b[1])
                ua = area_b + (q[2] - q[0]) * (q[3] - q[1]) - iw * ih if criterion == -1 else area_b
                out[n, k] = iw * ih / ua
    return out


def ref_3d_overlaps(dt, gt, three_d):
    """Overlaps (n_dt, n_gt) with shapely: BEV on camera (x, z), 3D adds the vertical extent [y - h, y]."""

    def poly(a, i):
        l, h, w = a["dimensions"][i]  # noqa: E741 (the in-memory order)
        x, y, z = a["location"][i]
        ry = a["rotation_y"][i]
        c, s = math.cos(ry), math.sin(ry)
        # rotation_y about camera y (down): heading (cos ry, -sin ry) in the (x, z) plane
        pts = [(x + c * dl + s * dw, z - s * dl + c * dw) for dl, dw in
               ((l / 2, w / 2), (-l / 2, w / 2), (-l / 2, -w / 2), (l / 2, -w / 2))]
        return Polygon(pts), y - h, y

    out = np.zeros((len(dt["name"]), len(gt["name"])))
    for i in range(len(dt["name"])):
        pd, top_d, bot_d = poly(dt, i)
        for j in range(len(gt["name"])):
            if gt["name"][j] == "DontCare" or pd.area == 0:
                continue
            pg, top_g, bot_g = poly(gt, j)
            inter = pd.intersection(pg).area
            if three_d:
                dh = max(0.0, min(bot_d, bot_g) - max(top_d, top_g))
                vd, vg = pd.area * (bot_d - top_d), pg.area * (bot_g - top_g)
                out[i, j] = inter * dh / (vd + vg - inter * dh) if vd + vg > 0 else 0.0
            else:
                out[i, j] = inter / (pd.area + pg.area - inter)
    return out


def ref_statistics(ov, gt, dt, ign_gt, ign_dt, dc, metric, min_overlap, thresh, compute_fp, compute_aos):
    NO_DETECTION = -10000000
    det_size, gt_size = len(dt["name"]), len(gt["name"])
    scores = dt["score"]
    assigned = [False] * det_size
    below = [compute_fp and scores[j] < thresh for j in range(det_size)]
    tp = fp = fn = 0
    thresholds, delta = [], []
    for i in range(gt_size):
        if ign_gt[i] == -1:
            continue
        det_idx, valid_detection, max_overlap, assigned_ignored_det = -1, NO_DETECTION, 0, False
        for j in range(det_size):
            if ign_dt[j] == -1 or assigned[j] or below[j]:
                continue
            overlap = ov[j, i]
            if not compute_fp and overlap > min_overlap and scores[j] > valid_detection:
                det_idx, valid_detection = j, scores[j]
            elif (compute_fp and overlap > min_overlap and (overlap > max_overlap or assigned_ignored_det)
                  and ign_dt[j] == 0):
                max_overlap, det_idx, valid_detection, assigned_ignored_det = overlap, j, 1, False
            elif compute_fp and overlap > min_overlap and valid_detection == NO_DETECTION and ign_dt[j] == 1:
                det_idx, valid_detection, assigned_ignored_det = j, 1, True
        if valid_detection == NO_DETECTION and ign_gt[i] == 0:
            fn += 1
        elif valid_detection != NO_DETECTION and (ign_gt[i] == 1 or ign_dt[det_idx] == 1):
            assigned[det_idx] = True
        elif valid_detection != NO_DETECTION:
            tp += 1
            thresholds.append(scores[det_idx])
            delta.append(gt["alpha"][i] - dt["alpha"][det_idx])
            assigned[det_idx] = True
    similarity = -1
    if compute_fp:
        for j in range(det_size):
            if not (assigned[j] or ign_dt[j] == -1 or ign_dt[j] == 1 or below[j]):
                fp += 1
        nstuff = 0
        if metric == 0 and len(dc):
            ov_dc = ref_image_overlap(dt["bbox"], np.array(dc), 0)
            for i in range(len(dc)):
                for j in range(det_size):
                    if assigned[j] or ign_dt[j] in (-1, 1) or below[j]:
                        continue
                    if ov_dc[j, i] > min_overlap:
                        assigned[j] = True
                        nstuff += 1
        fp -= nstuff
        if compute_aos and (tp > 0 or fp > 0):
            similarity = sum((1.0 + np.cos(d)) / 2.0 for d in delta)
    return tp, fp, fn, similarity, thresholds


def ref_get_thresholds(scores, num_gt, num_sample_pts=41):
    scores = sorted(scores, reverse=True)
    current_recall, out = 0, []
    for i, score in enumerate(scores):
        l_recall = (i + 1) / num_gt
        r_recall = (i + 2) / num_gt if i < len(scores) - 1 else l_recall
        if (r_recall - current_recall) < (current_recall - l_recall) and i < len(scores) - 1:
            continue
        out.append(score)
        current_recall += 1 / (num_sample_pts - 1.0)
    return out


def ref_eval(gts, dts, cls, metric, min_overlap, difficulty):
    cleaned, overlaps, all_thresholds, num_valid = [], [], [], 0
    for gt, dt in zip(gts, dts):
        c = ref_clean_data(gt, dt, cls, difficulty)
        if metric == 0:
            ov = ref_image_overlap(dt["bbox"], gt["bbox"], -1)
        else:
            ov = ref_3d_overlaps(dt, gt, metric == 2)
        cleaned.append(c)
        overlaps.append(ov)
        num_valid += c[0]
        all_thresholds += ref_statistics(ov, gt, dt, c[1], c[2], c[3], metric, min_overlap, 0.0, False, False)[4]
    thresholds = ref_get_thresholds(all_thresholds, num_valid) if num_valid else []
    pr = np.zeros((len(thresholds), 4))
    for t, thresh in enumerate(thresholds):
        for gt, dt, c, ov in zip(gts, dts, cleaned, overlaps):
            tp, fp, fn, sim, _ = ref_statistics(ov, gt, dt, c[1], c[2], c[3], metric, min_overlap, thresh, True, True)
            pr[t] += [tp, fp, fn, 0.0 if sim == -1 else sim]
    prec, aos = np.zeros(41), np.zeros(41)
    for i in range(len(thresholds)):
        prec[i] = pr[i, 0] / (pr[i, 0] + pr[i, 1])
        aos[i] = pr[i, 3] / (pr[i, 0] + pr[i, 1])
    for i in range(len(thresholds)):
        prec[i], aos[i] = prec[i:].max(), aos[i:].max()
    ap = lambda p: (p[0::4].sum() / 11 * 100, p[1:].sum() / 40 * 100)  # noqa: E731
    return ap(prec), ap(aos)


def random_scene(rng, n_frames):
    """Frames mixing every rule: classes, difficulties near their limits, DontCare, overlapping GTs,
    duplicate and jittered detections, low detections, wrong-class detections."""
    gts, dts = [], []
    for _ in range(n_frames):
        objs = []
        for _ in range(rng.integers(0, 7)):
            name = rng.choice(["Car", "Car", "Car", "Car", "Van", "Pedestrian", "DontCare"])
            u, v = rng.uniform(0, 1100), rng.uniform(50, 250)
            height = rng.choice([20.0, 26.0, 30.0, 45.0, 80.0, 120.0])
            loc = [rng.uniform(-15, 15), rng.uniform(1.0, 2.0), rng.uniform(5, 50)]
            ry = rng.uniform(-math.pi, math.pi)
            objs.append((name, [u, v, u + height * 1.5, v + height], loc, ry, rng.choice([0, 0, 1, 2, 3]),
                         rng.choice([0.0, 0.0, 0.1, 0.2, 0.4, 0.6])))
        for o in list(objs):  # near-duplicates: detections then compete for several GTs
            if rng.uniform() < 0.3:
                objs.append((rng.choice(["Car", "Van"]), list(np.array(o[1]) + rng.normal(0, 3.0, 4)),
                             list(np.array(o[2]) + rng.normal(0, 0.15, 3)), o[3], o[4], o[5]))
        gt = anno(objs)
        dc = gt["name"] == "DontCare"
        gt["dimensions"][dc], gt["location"][dc], gt["rotation_y"][dc] = -1.0, -1000.0, -10.0
        gt["dimensions"][~dc] *= rng.uniform(0.7, 1.3, (int((~dc).sum()), 3))
        det_objs, scores = [], []
        for i, o in enumerate(objs):
            for _ in range(rng.integers(0, 3)):  # 0, 1 or 2 detections per object, jittered
                s = rng.uniform(0.02, 0.25)
                bbox = list(np.array(o[1]) + rng.normal(0, 8.0 * s, 4))
                loc = list(np.array(o[2]) + rng.normal(0, 0.8 * s, 3))
                det_objs.append((rng.choice(["Car", "Car", "Car", "Pedestrian"]), bbox, loc, o[3] + rng.normal(0, s)))
                scores.append(rng.uniform())
        for _ in range(rng.integers(0, 4)):  # clutter
            u, v, height = rng.uniform(0, 1100), rng.uniform(50, 250), rng.choice([20.0, 30.0, 60.0])
            det_objs.append(("Car", [u, v, u + 1.5 * height, v + height],
                             [rng.uniform(-15, 15), 1.6, rng.uniform(5, 50)], rng.uniform(-3, 3)))
            scores.append(rng.uniform())
        dt = anno(det_objs, scores)
        dt["alpha"] = dt["alpha"] + rng.normal(0, 0.3, len(scores))
        dt["dimensions"] *= rng.uniform(0.9, 1.1, dt["dimensions"].shape)
        gts.append(gt)
        dts.append(dt)
    return gts, dts


@pytest.mark.parametrize("seed", [0, 1])
def test_matches_a_loop_port_of_the_reference_code(seed):
    gts, dts = random_scene(np.random.default_rng(seed), 30)
    res = evaluate(gts, dts)
    checked = 0
    for m, (metric, thresholds) in enumerate((("bbox", (0.7,)), ("bev", (0.7, 0.5)), ("3d", (0.5,)))):
        for thr in thresholds:
            for d, diff in enumerate(("easy", "moderate", "hard")):
                (r11, r40), (aos11, aos40) = ref_eval(gts, dts, "car", m, thr, d)
                assert res[f"{metric}/{diff}/iou{thr}/R11"] == pytest.approx(r11, abs=1e-9), (metric, thr, diff)
                assert res[f"{metric}/{diff}/iou{thr}/R40"] == pytest.approx(r40, abs=1e-9), (metric, thr, diff)
                if metric == "bbox":
                    assert res[f"aos/{diff}/iou{thr}/R11"] == pytest.approx(aos11, abs=1e-9)
                    assert res[f"aos/{diff}/iou{thr}/R40"] == pytest.approx(aos40, abs=1e-9)
                checked += r40 > 0
    assert checked >= 8  # the scenes produce non-trivial APs, not just zeros
