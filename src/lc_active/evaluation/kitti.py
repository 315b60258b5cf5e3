"""KITTI-protocol object detection evaluation (2D box, BEV and 3D AP; AP11 and AP_R40; AOS), on CPU.

This follows the reference evaluator that SECOND, OpenPCDet and the light-curtain paper's code use
(``kitti_object_eval_python``: ``clean_data``, ``compute_statistic_jit``, ``get_thresholds``,
``eval_class``) rule for rule, but vectorised with numpy and with exact rotated IoU
(:mod:`lc_active.geometry.iou`) instead of a numba-CUDA kernel.

Protocol, per class and difficulty (easy / moderate / hard):

* A ground truth (GT) box counts if its class matches, its 2D box height is > 40 / 25 / 25 px (pixels of
  KITTI's native 1242x375 images), its occlusion is <= 0 / 1 / 2 and its truncation <= 0.15 / 0.3 / 0.5.
  A matching-class GT failing these, and every GT of the *neutral* class (``Van`` for ``Car``,
  ``Person_sitting`` for ``Pedestrian``), is *ignored*: a detection matched to it is neither TP nor FP,
  and missing it is no FN. Other classes do not take part.
* A detection of the class counts if its 2D box height is >= 40 / 25 / 25 px. Lower detections, of any
  class, are *ignored* detections: they can absorb a GT (which is then neither TP nor FN) but are never FPs
  (the reference code's rule, kept for comparability).
* ``DontCare`` GT regions remove unmatched detections that lie inside them (intersection over the
  detection's 2D area > the IoU threshold) from the FPs, for the 2D box metric only.
* Matching: GTs in label order; a first pass at score threshold 0 gives each GT the highest-scoring
  overlapping free detection (IoU strictly above the threshold) and collects the scores of the true
  positives; 41 score thresholds are picked from those scores at recalls 0, 1/40, ..., 1; then, at each
  threshold, each GT gets the free overlapping counted detection with the largest IoU (else the first
  ignored one), giving TP, FP and FN, precision = TP / (TP + FP) (0 where TP + FP = 0) and AOS similarity
  sum (1 + cos(delta alpha)) / 2 over TPs divided by TP + FP.
* Precision is interpolated (maximum over higher recalls) at the 41 sample points (0 beyond the last
  threshold). **AP11** averages points 0, 4, ..., 40 (the old KITTI metric and the paper's tables);
  **AP_R40** averages points 1, ..., 40. Values are in percent.
* As in the reference, the sample points are indexed by threshold count: at most one threshold per
  1/40 of recall, but one per TP when there are fewer than 40 counted GTs, so with N < 40 counted GTs
  even perfect detections score about N / 40 (12 GTs: AP_R40 = 27.5). Evaluate on >= 40 objects.
* Two IoU settings ``(bbox, bev, 3d)``: Car (0.7, 0.7, 0.7) and (0.7, 0.5, 0.5); Pedestrian and Cyclist
  (0.5, 0.5, 0.5) and (0.5, 0.25, 0.25). AOS is computed with the 2D-box matching.

Annotation dicts (one per frame, every array with one row per object, numpy):

=============  =========  ==================================================================
key            shape      meaning
=============  =========  ==================================================================
name           (N,) str   class name (``Car``, ``Van``, ``DontCare``, ...)
truncated      (N,)       truncation in [0, 1] (GT only; detections may omit it)
occluded       (N,)       occlusion level 0, 1, 2, 3 (GT only; detections may omit it)
alpha          (N,)       observation angle, radians; ``-10`` means unknown (then no AOS)
bbox           (N, 4)     2D box ``x1, y1, x2, y2`` in pixels **of the native resolution** (the
                          difficulty heights are defined on 1242x375 KITTI images; boxes of a
                          scaled rendering go through :func:`native_pixels`, as the converters'
                          ``image_scale`` and the command line's ``--scale`` do)
dimensions     (N, 3)     **l, h, w** in metres (length, height, width): the in-memory order of
                          the KITTI tools (the reference ``kitti_object_eval_python`` label
                          reader, SECOND, OpenPCDet's ``result.pkl``). The label *file* stores
                          the columns as ``h, w, l``; :mod:`lc_active.evaluation.kitti_labels`
                          reorders them when it reads and writes files.
location       (N, 3)     bottom-face centre in the camera frame (x right, y down, z forward), m
rotation_y     (N,)       yaw about camera y, radians
score          (N,)       detection confidence (detections only); any order, need not be sorted
=============  =========  ==================================================================

``DontCare`` rows need only a valid ``bbox``; their 3D fields (KITTI writes -1 / -1000 / -10) are not
read. Documented behaviour for edge cases: frames without GT or without detections are fine; a class
with no counted GT at a difficulty gets AP 0 (as the reference code); zero-size boxes overlap nothing
(IoU 0), so a zero-size detection is an FP unless it is an ignored detection; results do not depend on
the order of the detections except between detections with exactly equal scores (first one wins, as
in the reference). NaN or infinite values, negative sizes, missing keys and arrays of inconsistent
length raise ``ValueError`` naming the frame and key.

Label files: :mod:`lc_active.evaluation.kitti_labels` reads and writes them. Command line (scores label
folders and prints the paper-style tables, one row per detection folder)::

    python -m lc_active.evaluation.kitti GT_DIR DT_DIR [DT_DIR ...] [--classes Car] [--scale S]
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import torch

from lc_active.geometry.camera import PinholeCamera
from lc_active.geometry.frames import ego_to_cam, ego_to_kitti_boxes, kitti_to_ego_boxes, wrap_angle
from lc_active.evaluation.kitti_format import HWL_TO_LHW, LHW_TO_HWL, native_pixels
from lc_active.evaluation.kitti_labels import read_label_folder
from lc_active.geometry.iou import bev_and_3d_iou_aligned

__all__ = [
    "DIFFICULTIES",
    "HWL_TO_LHW",
    "LHW_TO_HWL",
    "IOU_SETTINGS",
    "counted_gt",
    "evaluate",
    "format_table",
    "main",
    "detections_to_kitti_anno",
    "difficulty_limits",
    "detections_to_kitti_annos",
    "gt_to_kitti_anno",
    "kitti_records",
    "native_pixels",
    "precision_curve",
    "project_boxes_to_image",
]

DIFFICULTIES = ("easy", "moderate", "hard")
_MIN_HEIGHT = (40.0, 25.0, 25.0)  # px
_MAX_OCCLUSION = (0, 1, 2)
_MAX_TRUNCATION = (0.15, 0.3, 0.5)
_NEUTRAL = {"car": "van", "pedestrian": "person_sitting"}
IOU_SETTINGS = {
    "car": ((0.7, 0.7, 0.7), (0.7, 0.5, 0.5)),
    "pedestrian": ((0.5, 0.5, 0.5), (0.5, 0.25, 0.25)),
    "cyclist": ((0.5, 0.5, 0.5), (0.5, 0.25, 0.25)),
}
"""Reference (bbox, bev, 3d) IoU thresholds per class, two settings each."""


def difficulty_limits(difficulty: str) -> tuple[float, int, float]:
    """KITTI's limits of one difficulty (``"easy"``, ``"moderate"``, ``"hard"``): the 2D box height in native pixels
    that an object must exceed, and the largest occlusion level and truncation it may have."""
    if difficulty not in DIFFICULTIES:
        raise ValueError(f"unknown difficulty {difficulty!r}; expected one of {DIFFICULTIES}")
    d = DIFFICULTIES.index(difficulty)
    return _MIN_HEIGHT[d], _MAX_OCCLUSION[d], _MAX_TRUNCATION[d]


_N_SAMPLE_PTS = 41
_METRICS = ("bbox", "bev", "3d")
_GT_KEYS = ("name", "truncated", "occluded", "alpha", "bbox", "dimensions", "location", "rotation_y")
_DT_KEYS = ("name", "alpha", "bbox", "dimensions", "location", "rotation_y", "score")
NEAR_PLANE_M = 0.01
"""Boxes are clipped at camera depth z = 1 cm before projection (parts behind the camera are invisible)."""


# --------------------------------------------------------------------------------------------------
# input checks and flattening


def _flatten(annos, kind: str, keys: tuple[str, ...]) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """Check per-frame annotation dicts and concatenate them.

    Returns:
        One dict with every frame's objects concatenated (float64 arrays, ``name`` as str, plus
        ``lname``: lower-case names) and the number of objects per frame (F,) int64.
    """
    if isinstance(annos, Mapping) or not isinstance(annos, Sequence):
        raise ValueError(f"{kind}_annos must be a list of per-frame annotation dicts, got {type(annos).__name__}")
    shapes = {k: (4,) if k == "bbox" else (3,) if k in ("dimensions", "location") else () for k in keys}
    frames = []
    for f, anno in enumerate(annos):
        if not isinstance(anno, Mapping):
            raise ValueError(f"{kind}_annos[{f}] must be a dict, got {type(anno).__name__}")
        missing = [k for k in keys if k not in anno]
        if missing:
            raise ValueError(f"{kind}_annos[{f}] lacks key(s) {missing}; a KITTI annotation dict needs {list(keys)}")
        names = np.asarray(anno["name"]).reshape(-1).astype(str)
        n = len(names)
        a = {"name": names}
        for k in keys[1:]:
            want = (n, *shapes[k])
            arr = np.asarray(anno[k], dtype=np.float64)
            if arr.size == 0 and n == 0:
                arr = arr.reshape(want)
            if arr.shape != want:
                raise ValueError(
                    f"{kind}_annos[{f}]['{k}'] has shape {arr.shape} but {n} names need shape {want}; "
                    "every array holds one row per object"
                )
            a[k] = arr
        frames.append(a)
    counts = np.array([len(a["name"]) for a in frames], dtype=np.int64)
    cat = {k: np.concatenate([np.zeros((0, *shapes[k])), *(a[k] for a in frames)]) for k in keys[1:]}
    cat["name"] = np.concatenate([np.zeros(0, dtype=str), *(a["name"] for a in frames)])
    cat["lname"] = np.char.lower(cat["name"])
    frame_of = np.repeat(np.arange(len(frames)), counts)
    real = cat["lname"] != "dontcare"  # DontCare rows carry only a 2D box
    for k in keys[1:]:
        finite = np.isfinite(cat[k])
        bad = ~(finite.all(1) if finite.ndim == 2 else finite) & (real | (k == "bbox"))
        if bad.any():
            raise ValueError(
                f"{kind}_annos[{frame_of[bad][0]}]['{k}'] contains NaN or infinite values; fix or drop those objects"
            )
    bad = (cat["dimensions"] < 0).any(1) & real
    if bad.any():
        raise ValueError(f"{kind}_annos[{frame_of[bad][0]}]['dimensions'] has negative sizes (only DontCare rows may)")
    return cat, counts


def _frame_pairs(n_a: np.ndarray, n_b: np.ndarray):
    """All (i, j) index pairs of objects in the same frame, as global indices into the concatenations."""
    per = n_a * n_b
    off_a, off_b = np.cumsum(n_a) - n_a, np.cumsum(n_b) - n_b
    frame = np.repeat(np.arange(len(per)), per)
    k = np.arange(per.sum()) - np.repeat(np.cumsum(per) - per, per)
    nb = n_b[frame]
    return off_a[frame] + k // np.maximum(nb, 1), off_b[frame] + k % np.maximum(nb, 1)


def _box_iou_2d(a: np.ndarray, b: np.ndarray, over_first: bool = False) -> np.ndarray:
    """Aligned 2D box overlaps (P,) of boxes (P, 4): IoU, or intersection / area(a) if ``over_first``."""
    iw = np.minimum(a[:, 2], b[:, 2]) - np.maximum(a[:, 0], b[:, 0])
    ih = np.minimum(a[:, 3], b[:, 3]) - np.maximum(a[:, 1], b[:, 1])
    inter = np.where((iw > 0) & (ih > 0), iw * ih, 0.0)
    area_a = (a[:, 2] - a[:, 0]) * (a[:, 3] - a[:, 1])
    union = area_a if over_first else area_a + (b[:, 2] - b[:, 0]) * (b[:, 3] - b[:, 1]) - inter
    return np.divide(inter, union, out=np.zeros_like(inter), where=union > 0)


def _ego_boxes(a: dict[str, np.ndarray]) -> torch.Tensor:
    """(N, 7) ego boxes of flattened annotation arrays (``dimensions`` in l, h, w)."""
    hwl = np.ascontiguousarray(a["dimensions"][:, LHW_TO_HWL])
    return kitti_to_ego_boxes(torch.from_numpy(a["location"]), torch.from_numpy(hwl), torch.from_numpy(a["rotation_y"]))


# --------------------------------------------------------------------------------------------------
# the protocol


def _greedy_match(cd, cg, rank, key, n_det, n_gt):
    """Sequential KITTI matching of the GTs of all frames at once, for T score thresholds at once.

    GTs are processed in rounds of increasing ``rank``; GTs in one round must not share candidate
    detections (then their order does not matter), and GTs that do share must have ranks in label order.

    Args:
        cd, cg: (C,) candidate (detection, GT) pairs, as indices in ``[0, n_det)`` and ``[0, n_gt)``, sorted
            by (rank, GT, detection in label order).
        rank: (C,) the round of each candidate's GT.
        key: (T, C) preference of each candidate (higher wins, first detection wins ties); -inf = unavailable.
    Returns:
        ``chosen`` (T, n_gt): the detection matched to each GT, -1 where none; ``assigned`` (T, n_det) bool.
    """
    T = key.shape[0]
    chosen = np.full((T, n_gt), -1, dtype=np.int64)
    assigned = np.zeros((T, n_det), dtype=bool)
    if len(cd) == 0:
        return chosen, assigned
    bounds = np.flatnonzero(np.r_[True, rank[1:] != rank[:-1], True])
    for lo, hi in zip(bounds[:-1], bounds[1:]):
        d, g = cd[lo:hi], cg[lo:hi]
        k = np.where(assigned[:, d], -np.inf, key[:, lo:hi])
        starts = np.flatnonzero(np.r_[True, g[1:] != g[:-1]])
        best = np.maximum.reduceat(k, starts, axis=1)
        group = np.repeat(np.arange(len(starts)), np.diff(np.r_[starts, len(g)]))
        pos = np.where((k == best[:, group]) & (k > -np.inf), np.arange(len(g)), len(g))
        first = np.minimum.reduceat(pos, starts, axis=1)
        t_idx, s_idx = np.nonzero(first < len(g))
        det = d[first[t_idx, s_idx]]
        assigned[t_idx, det] = True
        chosen[t_idx, g[starts[s_idx]]] = det
    return chosen, assigned


def _thresholds(tp_scores: np.ndarray, num_gt: int) -> np.ndarray:
    """Score thresholds at recalls 0, 1/40, ..., 1 (the reference ``get_thresholds``, same float steps)."""
    scores = np.sort(tp_scores)[::-1]
    n = len(scores)
    if n == 0:
        return scores
    i = np.arange(n)
    l_recall = (i + 1) / num_gt
    r_recall = np.where(i < n - 1, (i + 2) / num_gt, l_recall)
    picked, current, start = [], 0.0, 0
    while start < n:
        ok = ~((r_recall[start:] - current) < (current - l_recall[start:])) | (i[start:] == n - 1)
        j = start + int(np.argmax(ok))  # the last score always qualifies
        picked.append(scores[j])
        current += 1 / (_N_SAMPLE_PTS - 1.0)
        start = j + 1
    return np.asarray(picked)


def _interpolated(curve: np.ndarray) -> np.ndarray:
    """(41,) a precision-like curve at up to 41 thresholds, interpolated (max over higher recalls), 0 beyond."""
    p = np.zeros(_N_SAMPLE_PTS)
    p[: len(curve)] = np.maximum.accumulate(curve[::-1])[::-1]
    return p


def _ap(curve: np.ndarray) -> tuple[float, float]:
    """(AP11, AP_R40) in percent of a precision-like curve at up to 41 thresholds."""
    p = _interpolated(curve)
    return float(p[0::4].sum() / 11 * 100), float(p[1:].sum() / 40 * 100)


def _gt_ignore(gt: dict[str, np.ndarray], difficulty: int, cls: str) -> np.ndarray:
    """Role of each flattened GT (N,) int: 0 counted, 1 ignored (neutral class or too hard), -1 other class."""
    names = gt["lname"]
    height = gt["bbox"][:, 3] - gt["bbox"][:, 1]
    hard = (
        (gt["occluded"] > _MAX_OCCLUSION[difficulty])
        | (gt["truncated"] > _MAX_TRUNCATION[difficulty])
        | (height <= _MIN_HEIGHT[difficulty])
    )
    is_cls = names == cls
    return np.where(is_cls & ~hard, 0, np.where(is_cls | (names == _NEUTRAL.get(cls, "\0")), 1, -1))


def counted_gt(gt_annos: Sequence[Mapping], classes: Sequence[str] = ("Car",)) -> dict[str, int]:
    """Number of GT objects that count (are neither ignored nor of another class) per difficulty.

    Args:
        gt_annos: GT annotation dicts as for :func:`evaluate` (2D boxes in the pixels the difficulty
            heights are judged in: native resolution, see ``image_scale`` of the converters).
        classes: class names (case-insensitive).
    Returns:
        ``{"easy": n, "moderate": n, "hard": n}``; with several classes the keys are ``"{Class}/{difficulty}"``.
    """
    classes = (classes,) if isinstance(classes, str) else tuple(classes)
    gt, _ = _flatten(gt_annos, "gt", _GT_KEYS)
    out = {}
    for cls in classes:
        prefix = f"{cls}/" if len(classes) > 1 else ""
        for d, diff in enumerate(DIFFICULTIES):
            out[prefix + diff] = int((_gt_ignore(gt, d, cls.lower()) == 0).sum())
    return out


def _eval_metric(ov, pd, pg, gt, dt, gt_frame, dc_hit, thr, difficulty, cls, compute_aos, curve=False):
    """AP11, AP_R40 (and AOS versions) of one class, metric, IoU threshold and difficulty; with ``curve``
    the (41,) interpolated precision instead."""
    ign_gt = _gt_ignore(gt, difficulty, cls)
    h_dt = np.abs(dt["bbox"][:, 3] - dt["bbox"][:, 1])
    ign_dt = np.where(h_dt < _MIN_HEIGHT[difficulty], 1, np.where(dt["lname"] == cls, 0, -1))
    n_valid = int((ign_gt == 0).sum())

    c = (ov > thr) & (ign_gt[pg] != -1) & (ign_dt[pd] != -1)
    # Work on the detections and GTs that take part in matching, renumbered 0.. in label order.
    ud, cd = np.unique(pd[c], return_inverse=True)
    ug, cg = np.unique(pg[c], return_inverse=True)
    cov = ov[c]
    # A GT sharing no candidate detection with another GT can be matched in the first round; the others
    # follow one per frame per round in label order, the reference's sequential order.
    shared = np.bincount(cd, minlength=len(ud))[cd] > 1
    alone = np.bincount(cg, weights=shared, minlength=len(ug)) == 0
    frames = gt_frame[ug[~alone]]  # ascending, as ug is
    rank = np.zeros(len(ug), dtype=np.int64)
    rank[~alone] = 1 + np.arange(len(frames)) - np.searchsorted(frames, frames, side="left")
    rank = rank[cg]
    # A lone GT with a single candidate simply gets it whenever it is available: no matching needed.
    single = (alone & (np.bincount(cg, minlength=len(ug)) == 1))[cg]
    sd, sg = cd[single], cg[single]
    order = np.lexsort((cd, cg, rank))
    order = order[~single[order]]
    cd, cg, cov, rank = cd[order], cg[order], cov[order], rank[order]
    score, dign, gign = dt["score"][ud], ign_dt[ud], ign_gt[ug]

    # pass 1: highest score wins; the scores of the true positives pick the thresholds
    chosen = _greedy_match(cd, cg, rank, score[cd][None], len(ud), len(ug))[0][0]
    chosen[sg] = sd
    tp1 = (chosen >= 0) & (gign == 0)
    tp1[tp1] &= dign[chosen[tp1]] == 0
    thresholds = _thresholds(score[chosen[tp1]], n_valid)
    T = len(thresholds)
    if T == 0:
        return np.zeros(_N_SAMPLE_PTS) if curve else ((0.0, 0.0), ((0.0, 0.0) if compute_aos else None))

    # pass 2, all thresholds at once: largest IoU among counted detections, else the first ignored one
    above = score[None, :] >= thresholds[:, None]  # (T, U)
    key = np.where(above[:, cd], np.where(dign[cd] == 0, 2.0 + cov, 1.0)[None], -np.inf)
    chosen, assigned = _greedy_match(cd, cg, rank, key, len(ud), len(ug))
    chosen[:, sg] = np.where(above[:, sd], sd[None], -1)
    assigned[:, sd] = above[:, sd]
    tp_mask = (chosen >= 0) & (gign == 0)[None] & (dign[np.maximum(chosen, 0)] == 0)
    tp = tp_mask.sum(1)
    # FP: counted detections above the threshold that no GT took
    counted_scores = np.sort(dt["score"][ign_dt == 0])
    n_above = len(counted_scores) - np.searchsorted(counted_scores, thresholds, side="left")
    fp = n_above - (assigned & (dign == 0)[None]).sum(1)
    if dc_hit is not None:  # ... minus those inside a DontCare region (2D metric)
        dc_det = np.flatnonzero(dc_hit & (ign_dt == 0))
        where = np.minimum(np.searchsorted(ud, dc_det), max(len(ud) - 1, 0))
        taken = assigned[:, where] & (ud[where] == dc_det)[None] if len(ud) else np.zeros((T, len(dc_det)), bool)
        fp -= ((dt["score"][dc_det][None, :] >= thresholds[:, None]) & ~taken).sum(1)
    precision = np.divide(tp, tp + fp, out=np.zeros(T), where=(tp + fp) > 0)
    if curve:
        return _interpolated(precision)
    ap = _ap(precision)
    if not compute_aos:
        return ap, None
    delta = gt["alpha"][ug][None, :] - dt["alpha"][ud][np.maximum(chosen, 0)]
    similarity = np.where(tp_mask, (1.0 + np.cos(delta)) / 2.0, 0.0).sum(1)
    return ap, _ap(np.divide(similarity, tp + fp, out=np.zeros(T), where=(tp + fp) > 0))


def _prepare(gt_annos, dt_annos, classes: tuple[str, ...]):
    """Checked inputs and the overlaps of every (detection, GT) pair that can match (see :func:`evaluate`)."""
    gt, n_gt = _flatten(gt_annos, "gt", _GT_KEYS)
    dt, n_dt = _flatten(dt_annos, "dt", _DT_KEYS)
    if len(n_gt) != len(n_dt):
        raise ValueError(
            f"got {len(n_gt)} GT frames but {len(n_dt)} detection frames; pass one detection dict per GT frame, "
            "in the same order (a dict of empty arrays for a frame without detections)"
        )
    for cls in classes:
        if cls.lower() not in IOU_SETTINGS:
            raise ValueError(f"unknown class {cls!r}: the KITTI protocol defines {sorted(IOU_SETTINGS)}")
    gt_frame = np.repeat(np.arange(len(n_gt)), n_gt)
    # AOS needs every detection's alpha (-10 = none); with no detection at all it is 0, as AP is
    compute_aos = not (dt["alpha"] == -10).any()

    # overlaps of every (detection, GT) pair in the same frame
    pd, pg = _frame_pairs(n_dt, n_gt)
    dontcare = gt["lname"] == "dontcare"
    overlaps = {"bbox": _box_iou_2d(dt["bbox"][pd], gt["bbox"][pg])}
    # 3D overlaps only where the BEV circumcircles meet (DontCare rows have no 3D box)
    radius_dt = np.hypot(dt["dimensions"][:, 0], dt["dimensions"][:, 2]) / 2  # hypot(l, w) / 2
    radius_gt = np.hypot(gt["dimensions"][:, 0], gt["dimensions"][:, 2]) / 2
    gap = np.hypot(*(dt["location"][pd][:, [0, 2]] - gt["location"][pg][:, [0, 2]]).T)
    near = np.flatnonzero(~dontcare[pg] & (gap <= radius_dt[pd] + radius_gt[pg] + 1e-6))
    bev, iou3 = np.zeros(len(pd)), np.zeros(len(pd))
    if len(near):
        b, t = bev_and_3d_iou_aligned(_ego_boxes(dt)[pd[near]], _ego_boxes(gt)[pg[near]])
        bev[near], iou3[near] = b.numpy(), t.numpy()
    overlaps["bev"], overlaps["3d"] = bev, iou3
    dc_pair = dontcare[pg]
    dc_det, dc_ov = pd[dc_pair], _box_iou_2d(dt["bbox"][pd[dc_pair]], gt["bbox"][pg[dc_pair]], over_first=True)
    # only pairs above the lowest IoU threshold can ever match
    lowest = min(t for cls in classes for setting in IOU_SETTINGS[cls.lower()] for t in setting)
    keep = (overlaps["bbox"] > lowest) | (bev > lowest) | (iou3 > lowest)
    pd, pg = pd[keep], pg[keep]
    overlaps = {k: v[keep] for k, v in overlaps.items()}
    return overlaps, pd, pg, gt, dt, gt_frame, dc_det, dc_ov, compute_aos


def _dontcare_hits(n_dt: int, dc_det: np.ndarray, dc_ov: np.ndarray, thr: float) -> np.ndarray:
    """(n_dt,) bool: detections covered by a DontCare region beyond ``thr`` (2D metric only; see ``_prepare``)."""
    hit = np.zeros(n_dt, bool)
    hit[dc_det[dc_ov > thr]] = True
    return hit


def evaluate(
    gt_annos: Sequence[Mapping],
    dt_annos: Sequence[Mapping],
    classes: Sequence[str] = ("Car",),
) -> dict[str, float]:
    """KITTI-protocol AP of detections against ground truth (see the module docstring for the rules).

    Args:
        gt_annos: one GT annotation dict per frame (keys ``name, truncated, occluded, alpha, bbox,
            dimensions, location, rotation_y``; KITTI camera frame, metres, radians, pixels).
            ``dimensions`` are **l, h, w** (the KITTI tools' in-memory order, not the label file's
            h, w, l).
        dt_annos: one detection annotation dict per frame, same frames in the same order (keys
            ``name, alpha, bbox, dimensions, location, rotation_y, score``).
        classes: class names to evaluate (case-insensitive): ``Car``, ``Pedestrian`` or ``Cyclist``.
    Returns:
        Flat dict of percentages keyed ``"{metric}/{difficulty}/iou{threshold}/{R11|R40}"``, metric in
        ``bbox, bev, 3d, aos``, difficulty in ``easy, moderate, hard``, e.g. ``"3d/moderate/iou0.5/R11"``
        (``aos`` at the 2D-box thresholds; only when no detection has alpha = -10; 0 without any detection). With more than one
        class, every key is prefixed with ``"{Class}/"``.
    """
    classes = (classes,) if isinstance(classes, str) else tuple(classes)
    overlaps, pd, pg, gt, dt, gt_frame, dc_det, dc_ov, compute_aos = _prepare(gt_annos, dt_annos, classes)

    results: dict[str, float] = {}
    for cls_name in classes:
        cls = cls_name.lower()
        prefix = f"{cls_name}/" if len(classes) > 1 else ""
        for m, metric in enumerate(_METRICS):
            for thr in sorted({setting[m] for setting in IOU_SETTINGS[cls]}, reverse=True):
                dc_hit = _dontcare_hits(len(dt["score"]), dc_det, dc_ov, thr) if metric == "bbox" else None
                for d, diff in enumerate(DIFFICULTIES):
                    (r11, r40), aos = _eval_metric(
                        overlaps[metric], pd, pg, gt, dt, gt_frame, dc_hit, thr, d, cls,
                        compute_aos and metric == "bbox",
                    )
                    results[f"{prefix}{metric}/{diff}/iou{thr:g}/R11"] = r11
                    results[f"{prefix}{metric}/{diff}/iou{thr:g}/R40"] = r40
                    if aos is not None:
                        results[f"{prefix}aos/{diff}/iou{thr:g}/R11"] = aos[0]
                        results[f"{prefix}aos/{diff}/iou{thr:g}/R40"] = aos[1]
    return results


def precision_curve(
    gt_annos: Sequence[Mapping],
    dt_annos: Sequence[Mapping],
    cls: str = "Car",
    metric: str = "3d",
    difficulty: str = "moderate",
    iou: float = 0.5,
) -> np.ndarray:
    """The interpolated precision behind one of :func:`evaluate`'s APs, to see where an AP comes from.

    Args:
        gt_annos, dt_annos: as :func:`evaluate`.
        cls: class name; metric: ``bbox``, ``bev`` or ``3d``; difficulty: ``easy``, ``moderate`` or ``hard``;
        iou: one of the class's IoU thresholds for the metric (Car: 0.7, and 0.5 for ``bev`` / ``3d``).
    Returns:
        (41,) float64: the interpolated precision (maximum over higher recalls, 0 beyond the last threshold) at
        sample points 0..40, one per 1/40 of recall (with >= 40 counted GTs). ``curve[0::4].sum() / 11 * 100``
        is AP11 and ``curve[1:].sum() / 40 * 100`` AP_R40. AP11 samples recall only at 0, 0.1, ..., 1, so when
        the largest recall reached crosses a tenth, AP11 moves by the precision there over 11.
    """
    if metric not in _METRICS or difficulty not in DIFFICULTIES or cls.lower() not in IOU_SETTINGS:
        raise ValueError(f"unknown metric / difficulty / class {metric!r} / {difficulty!r} / {cls!r}: "
                         f"choose from {_METRICS}, {DIFFICULTIES}, {sorted(IOU_SETTINGS)}")
    m = _METRICS.index(metric)
    allowed = sorted({setting[m] for setting in IOU_SETTINGS[cls.lower()]})
    if iou not in allowed:
        raise ValueError(f"iou {iou} is not a KITTI threshold of {metric} for {cls}: choose from {allowed}")
    overlaps, pd, pg, gt, dt, gt_frame, dc_det, dc_ov, _ = _prepare(gt_annos, dt_annos, (cls,))
    dc_hit = _dontcare_hits(len(dt["score"]), dc_det, dc_ov, iou) if metric == "bbox" else None
    return _eval_metric(overlaps[metric], pd, pg, gt, dt, gt_frame, dc_hit, iou, DIFFICULTIES.index(difficulty),
                        cls.lower(), False, curve=True)

def format_table(
    results: Mapping[str, float] | Mapping[str, Mapping[str, float]],
    metrics: Sequence[str] = ("3d", "bev"),
    thresholds: Sequence[float] = (0.5, 0.7),
    difficulty: str = "moderate",
    ap: str = "R11",
) -> str:
    """Paper-style Markdown table: one row per result dict, one column per (metric, IoU threshold).

    Args:
        results: one :func:`evaluate` dict, or ``{row label: evaluate dict}`` (e.g. per curtain step).
        metrics, thresholds: the columns, e.g. 3D and BEV AP at IoU 0.5 and 0.7 (the paper's tables).
        difficulty: ``easy``, ``moderate`` (the paper's choice) or ``hard``.
        ap: ``"R11"`` (the paper's tables) or ``"R40"``.
    Returns:
        The table as a string; values in percent with two decimals, ``-`` where a key is missing.
    """
    if difficulty not in DIFFICULTIES or ap not in ("R11", "R40"):
        raise ValueError(f"difficulty must be one of {DIFFICULTIES} and ap 'R11' or 'R40', got {difficulty!r}, {ap!r}")
    rows = {"": results} if all(isinstance(v, (int, float)) for v in results.values()) else results
    names = {"3d": "3D", "bev": "BEV", "bbox": "2D", "aos": "AOS"}
    cols = [(m, t) for m in metrics for t in thresholds]
    ap_name = "AP11" if ap == "R11" else "AP_R40"
    head = ["", *[f"{names.get(m, m)} {ap_name} @{t:g}" for m, t in cols]]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for label, res in rows.items():
        cells = [res.get(f"{m}/{difficulty}/iou{t:g}/{ap}") for m, t in cols]
        lines.append("| " + " | ".join([str(label), *("-" if v is None else f"{v:.2f}" for v in cells)]) + " |")
    return "\n".join(lines)


# --------------------------------------------------------------------------------------------------
# converters from the detector's ego boxes


def project_boxes_to_image(boxes: torch.Tensor, camera: PinholeCamera) -> tuple[np.ndarray, np.ndarray]:
    """2D image boxes of ego boxes: the extent of the projected box, clipped to the image.

    The part of each box behind the near plane (camera depth ``NEAR_PLANE_M``) is cut off first: the
    projected points are the box corners in front of it and the crossings of the 12 edges with it.

    Args:
        boxes: (N, 7) ego boxes ``(x, y, z, l, w, h, yaw)``, metres, radians.
        camera: the pinhole camera (its frame is the ego frame's axis permutation, same origin).
    Returns:
        ``bbox`` (N, 4) float64 ``x1, y1, x2, y2`` in pixels, clipped to ``[0, width] x [0, height]``, and
        ``visible`` (N,) bool: some part is in front of the camera and the box meets the image.
        Invisible rows have ``bbox`` = 0.
    """
    b = boxes.detach().double().cpu()
    sx = torch.tensor([1, 1, -1, -1, 1, 1, -1, -1], dtype=b.dtype) * 0.5
    sy = torch.tensor([1, -1, -1, 1, 1, -1, -1, 1], dtype=b.dtype) * 0.5
    sz = torch.tensor([-1, -1, -1, -1, 1, 1, 1, 1], dtype=b.dtype) * 0.5
    lx, ly, lz = b[:, 3:4] * sx, b[:, 4:5] * sy, b[:, 5:6] * sz
    c, s = torch.cos(b[:, 6:7]), torch.sin(b[:, 6:7])
    corners = torch.stack((b[:, 0:1] + c * lx - s * ly, b[:, 1:2] + s * lx + c * ly, b[:, 2:3] + lz), -1)
    cam = ego_to_cam(corners)  # (N, 8, 3)
    edges = torch.tensor(
        [[0, 1], [1, 2], [2, 3], [3, 0], [4, 5], [5, 6], [6, 7], [7, 4], [0, 4], [1, 5], [2, 6], [3, 7]]
    )
    p, q = cam[:, edges[:, 0]], cam[:, edges[:, 1]]  # (N, 12, 3)
    dz = q[..., 2] - p[..., 2]
    t = (NEAR_PLANE_M - p[..., 2]) / torch.where(dz == 0, torch.ones_like(dz), dz)
    crossing = ((p[..., 2] - NEAR_PLANE_M) * (q[..., 2] - NEAR_PLANE_M) < 0) & (dz != 0)
    hits = p + t.clamp(0, 1)[..., None] * (q - p)
    pts = torch.cat((cam, hits), 1)  # (N, 20, 3)
    ok = torch.cat((cam[..., 2] >= NEAR_PLANE_M, crossing), 1)
    uv = camera.project(torch.where(ok[..., None], pts, torch.ones_like(pts)))
    inf = torch.tensor(math.inf, dtype=b.dtype)
    lo = torch.where(ok[..., None], uv, inf).amin(1)
    hi = torch.where(ok[..., None], uv, -inf).amax(1)
    W, H = float(camera.width), float(camera.height)
    visible = ok.any(1) & (hi[:, 0] > 0) & (lo[:, 0] < W) & (hi[:, 1] > 0) & (lo[:, 1] < H)
    bbox = torch.stack((lo[:, 0].clamp(0, W), lo[:, 1].clamp(0, H), hi[:, 0].clamp(0, W), hi[:, 1].clamp(0, H)), 1)
    bbox = torch.where(visible[:, None], bbox, torch.zeros_like(bbox))
    return bbox.numpy(), visible.numpy()


def _kitti_fields(boxes: torch.Tensor) -> dict[str, np.ndarray]:
    """KITTI camera-box fields of ego boxes (N, 7): alpha, dimensions (l, h, w), location, rotation_y."""
    location, hwl, rotation_y = ego_to_kitti_boxes(boxes.detach().double().cpu())
    # observation angle: rotation_y minus the azimuth of the box centre seen from the camera
    alpha = wrap_angle(rotation_y - torch.atan2(location[:, 0], location[:, 2]))
    return {"alpha": alpha.numpy(), "dimensions": hwl[:, HWL_TO_LHW].numpy(), "location": location.numpy(),
            "rotation_y": rotation_y.numpy()}


def _check_ego(boxes, what: str) -> None:
    if not isinstance(boxes, torch.Tensor) or boxes.dim() != 2 or boxes.shape[1] != 7:
        shape = tuple(boxes.shape) if isinstance(boxes, torch.Tensor) else type(boxes).__name__
        raise ValueError(f"{what} must be a torch.Tensor (N, 7) of ego boxes (x, y, z, l, w, h, yaw), got {shape}")
    if not bool(torch.isfinite(boxes).all()):
        raise ValueError(f"{what} contains NaN or infinite values; drop or fix those boxes first")
    if bool((boxes[:, 3:6] < 0).any()):
        raise ValueError(f"{what} has negative sizes l, w or h")


def detections_to_kitti_annos(
    boxes: Sequence[torch.Tensor],
    scores: Sequence[torch.Tensor],
    camera: PinholeCamera,
    name: str = "Car",
    image_scale: float = 1.0,
) -> list[dict[str, np.ndarray]]:
    """Detector output of many frames -> KITTI detection annotation dicts, converted in one batch.

    2D boxes are projected from the 3D boxes and clipped to the image (:func:`project_boxes_to_image`),
    then expressed in native pixels (:func:`native_pixels`); detections entirely behind the camera or
    outside the image are dropped (as the reference pipeline does); alpha is computed from the position
    and heading; truncated = occluded = 0; ``dimensions`` are l, h, w.

    Args:
        boxes: per frame, (D_f, 7) ego boxes ``(x, y, z, l, w, h, yaw)``, metres, radians, any device.
        scores: per frame, (D_f,) confidences, any order.
        camera: the camera whose image defines the 2D boxes (the same for all frames).
        name: class name of all detections.
        image_scale: ``camera``'s resolution relative to the dataset's native one (``Scene.image_scale``).
    Returns:
        One dict of numpy arrays per frame with the kept detections, in their input order.
    """
    if len(boxes) != len(scores):
        raise ValueError(f"got boxes for {len(boxes)} frames but scores for {len(scores)}; pass one of each per frame")
    for f, (b, sc) in enumerate(zip(boxes, scores)):
        _check_ego(b, f"boxes[{f}]")
        if not isinstance(sc, torch.Tensor) or sc.shape != (b.shape[0],):
            shape = tuple(sc.shape) if isinstance(sc, torch.Tensor) else type(sc).__name__
            raise ValueError(f"scores[{f}] must be a torch.Tensor ({b.shape[0]},), one per box, got {shape}")
    counts = [b.shape[0] for b in boxes]
    all_boxes = torch.cat([torch.zeros(0, 7, dtype=torch.float64), *(b.detach().cpu().double() for b in boxes)])
    all_scores = torch.cat([torch.zeros(0, dtype=torch.float64), *(sc.detach().cpu().double() for sc in scores)])
    if not bool(torch.isfinite(all_scores).all()):
        raise ValueError("scores contain NaN or infinite values")
    bbox, visible = project_boxes_to_image(all_boxes, camera)
    fields = _kitti_fields(all_boxes)
    fields.update(bbox=native_pixels(bbox, image_scale), score=all_scores.numpy())
    annos, start = [], 0
    for n in counts:
        keep = np.flatnonzero(visible[start : start + n]) + start
        anno = {"name": np.full(len(keep), name), "truncated": np.zeros(len(keep)), "occluded": np.zeros(len(keep))}
        anno.update({k: v[keep] for k, v in fields.items()})
        annos.append(anno)
        start += n
    return annos


def detections_to_kitti_anno(
    boxes: torch.Tensor, scores: torch.Tensor, camera: PinholeCamera, name: str = "Car", image_scale: float = 1.0
) -> dict[str, np.ndarray]:
    """Detector output of one frame, boxes (D, 7) and scores (D,), -> its KITTI detection annotation dict;
    see :func:`detections_to_kitti_annos` (faster for many frames)."""
    return detections_to_kitti_annos([boxes], [scores], camera, name, image_scale)[0]


def gt_to_kitti_anno(
    boxes: torch.Tensor,
    names: Sequence[str],
    bbox: np.ndarray | None = None,
    truncated: np.ndarray | None = None,
    occluded: np.ndarray | None = None,
    camera: PinholeCamera | None = None,
    image_scale: float = 1.0,
) -> dict[str, np.ndarray]:
    """Ego-frame GT of one frame -> KITTI GT annotation dict (no object is dropped).

    Args:
        boxes: (G, 7) ego boxes ``(x, y, z, l, w, h, yaw)``, metres, radians.
        names: (G,) class names.
        bbox: (G, 4) 2D boxes ``x1, y1, x2, y2`` in inclusive pixel indices of the scene's image
            (``Scene.bbox2d``); if None they are projected with ``camera`` (continuous coordinates;
            invisible objects get a zero box, which every difficulty ignores).
        truncated: (G,) in [0, 1]; occluded: (G,) in {0, 1, 2, 3}. Default 0 (fully visible).
        camera: needed only when ``bbox`` is None.
        image_scale: resolution of that image relative to the dataset's native one (``Scene.image_scale``);
            the returned 2D boxes are in native pixels (:func:`native_pixels`, inclusive for given boxes).
    Returns:
        Dict of numpy arrays, alpha computed from position and heading, ``dimensions`` l, h, w.
    """
    _check_ego(boxes, "boxes")
    G = boxes.shape[0]
    names = np.asarray(names, dtype=str).reshape(-1)
    if len(names) != G:
        raise ValueError(f"got {len(names)} names for {G} boxes; pass one name per box")
    inclusive = bbox is not None
    if bbox is None:
        if camera is None:
            raise ValueError("pass either the 2D boxes (bbox) or the camera to project them with")
        bbox = project_boxes_to_image(boxes, camera)[0]
    fields = {"bbox": (bbox, (G, 4)), "truncated": (truncated, (G,)), "occluded": (occluded, (G,))}
    anno = {"name": names}
    for key, (value, shape) in fields.items():
        arr = np.zeros(shape) if value is None else np.asarray(value, dtype=np.float64)
        if arr.shape != shape:
            raise ValueError(f"{key} has shape {arr.shape}, expected {shape} for {G} boxes")
        anno[key] = arr
    anno["bbox"] = native_pixels(anno["bbox"], image_scale, inclusive)
    anno.update(_kitti_fields(boxes))
    return anno


def kitti_records(scenes, steps) -> list[tuple[str, tuple[dict, list[dict]]]]:
    """``(frame id, (GT annotation, [detections after k = 0..K curtains]))`` per scene of a loop run
    (``steps`` from ``ActivePerception.run`` on ``scenes``, a batched ``Scene``: anything with ``camera``,
    ``image_scale``, ``frame_ids``, ``boxes``, ``names``, ``bbox2d``, ``truncated``, ``occluded``; each step has
    ``detections``, one dict with ego ``boxes`` and ``scores`` per scene), as KITTI annotations, 2D boxes in native
    pixels. Used by the curtain sweep, the timing study and the shipped models' check."""
    per_step = [
        detections_to_kitti_annos([d["boxes"] for d in s.detections], [d["scores"] for d in s.detections], scenes.camera,
                                  image_scale=scenes.image_scale)
        for s in steps
    ]
    records = []
    for b, frame_id in enumerate(scenes.frame_ids):
        gt = gt_to_kitti_anno(
            scenes.boxes[b].cpu(), scenes.names[b], scenes.bbox2d[b].cpu().numpy(),
            scenes.truncated[b].cpu().numpy(), scenes.occluded[b].cpu().numpy(), image_scale=scenes.image_scale,
        )
        records.append((frame_id, (gt, [annos[b] for annos in per_step])))
    return records


# --------------------------------------------------------------------------------------------------
# command line


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m lc_active.evaluation.kitti GT_DIR DT_DIR [DT_DIR ...] [--classes Car] [--scale S]``.

    Scores folders of KITTI label files (:mod:`lc_active.evaluation.kitti_labels`) and prints the counted
    GT per difficulty and the paper-style tables (AP11 and AP_R40; one row per detection folder). Frames
    are the GT folder's files; a frame without a detection file has no detections (the count is printed).
    Returns the exit status (0, or 2 for bad input, with the reason on stderr).
    """
    parser = argparse.ArgumentParser(
        prog="python -m lc_active.evaluation.kitti",
        description="KITTI-protocol AP (3D and BEV, AP11 and AP_R40) of folders of KITTI label files.",
    )
    parser.add_argument("gt_dir", metavar="GT_DIR", help="ground-truth label folder (<frame>.txt, 15 columns)")
    parser.add_argument("dt_dirs", metavar="DT_DIR", nargs="+",
                        help="detection label folder(s) (<frame>.txt, 16 columns with the score); one table row each")
    parser.add_argument("--classes", nargs="+", default=["Car"], help="classes to evaluate (default: Car)")
    parser.add_argument("--scale", type=float, default=1.0,
                        help="resolution of the image the files' 2D boxes refer to, relative to the dataset's native "
                             "one (e.g. 0.5 for boxes on a half-resolution rendering of 1242x375): difficulty heights "
                             "are judged in native pixels (default 1.0: the boxes are native)")
    parser.add_argument("--difficulty", default="moderate", choices=DIFFICULTIES, help="table difficulty (default moderate)")
    args = parser.parse_args(argv)
    try:
        for cls in args.classes:
            if cls.lower() not in IOU_SETTINGS:
                raise ValueError(f"unknown class {cls!r}: the KITTI protocol defines {sorted(IOU_SETTINGS)}")
        frames, gts, _ = read_label_folder(args.gt_dir, scale=args.scale)
        print(f"{args.gt_dir}: {len(frames)} frames; 2D boxes read at scale {args.scale:g} of the native resolution")
        detections = {}
        for d in args.dt_dirs:
            _, dts, missing = read_label_folder(d, frames, detections=True, scale=args.scale)
            extra = len({p.stem for p in Path(d).glob("*.txt")} - set(frames))
            label = Path(d).name if len({Path(x).name for x in args.dt_dirs}) == len(args.dt_dirs) else d
            detections[label] = dts
            if missing:
                print(f"{d}: {len(missing)} of {len(frames)} frames have no detection file "
                      f"(scored as frames without detections), e.g. {missing[0]}.txt")
            if extra:
                print(f"{d}: {extra} detection files have no ground-truth file in {args.gt_dir} (ignored)")
    except (FileNotFoundError, ValueError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    for cls in args.classes:
        counts = counted_gt(gts, (cls,))
        print(f"\n{cls}: counted GT (easy / moderate / hard): {counts['easy']} / {counts['moderate']} / {counts['hard']}")
        results = {label: evaluate(gts, dts, classes=(cls,)) for label, dts in detections.items()}
        thresholds = sorted({setting[2] for setting in IOU_SETTINGS[cls.lower()]})  # the class's 3D/BEV IoUs
        for ap in ("R11", "R40"):
            print(f"\n{cls}, {args.difficulty}, {'11-point AP (the paper)' if ap == 'R11' else '40-point AP_R40'}:")
            print(format_table(results, thresholds=thresholds, difficulty=args.difficulty, ap=ap))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
