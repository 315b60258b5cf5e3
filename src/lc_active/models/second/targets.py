"""Target assignment (SECOND's ``nearest_iou_similarity`` with matched 0.6 / unmatched 0.45, or rotated BEV IoU).

``matching="nearest_bev"`` is SECOND's rule: anchors and GT boxes are snapped to 0 or 90 degrees and compared as
axis-aligned rectangles, so every GT box, whatever its heading, matches the 0 or 90 degree anchors as if it were
aligned with them, and its positives carry a heading residual of up to 45 degrees. ``matching="rotated"`` compares
the rotated rectangles themselves (:func:`lc_active.geometry.iou.bev_iou`); with anchors at more headings (e.g.
0, 45, 90, 135 degrees) a GT box then matches the anchors of the nearest heading, with a residual of at most
half their spacing.

``regressed_positives`` picks the positives whose box is trained when ``regress_min_points > 0``: those on a car that
the input cloud has points on (a car without any is labelled, but nothing in the cloud says where its box is).
"""

from __future__ import annotations

import math
from typing import Sequence

import torch

from lc_active.geometry.boxes import points_in_boxes
from lc_active.geometry.iou import bev_iou

from .box_coder import encode_boxes

__all__ = ["MATCHINGS", "check_matching", "limit_period", "nearest_bev_aabb", "aligned_iou", "assign_targets", "direction_target",
           "regressed_positives", "cell_targets", "POINT_MARGIN_M"]

MATCHINGS = ("nearest_bev", "rotated")

#: GT boxes are grown by this (m) on every side when counting their input points: the points lie on the surface,
#: i.e. on the box boundary (the oracle planner and ``benchmarks/box_regression.py`` count alike).
POINT_MARGIN_M = 0.1


def limit_period(val: torch.Tensor, offset: float = 0.5, period: float = math.pi) -> torch.Tensor:
    """``val - floor(val / period + offset) * period``: maps into ``[-offset * period, (1 - offset) * period)``."""
    return val - torch.floor(val / period + offset) * period


def nearest_bev_aabb(boxes: torch.Tensor) -> torch.Tensor:
    """Boxes (..., 7) -> axis-aligned BEV rectangles (..., 4) ``(x1, y1, x2, y2)`` after snapping yaw to 0 or 90°.

    A box whose yaw is within 45° of the y-axis (``|limit_period(yaw, 0.5, pi)| > pi/4``) has its
    length along y, else along x.
    """
    along_y = limit_period(boxes[..., 6], 0.5, math.pi).abs() > math.pi / 4
    ex = torch.where(along_y, boxes[..., 4], boxes[..., 3]) / 2
    ey = torch.where(along_y, boxes[..., 3], boxes[..., 4]) / 2
    x, y = boxes[..., 0], boxes[..., 1]
    return torch.stack((x - ex, y - ey, x + ex, y + ey), dim=-1)


def check_matching(matching: str, anchor_rotations: Sequence[float]) -> None:
    """Refuse a matching rule that cannot tell the anchors apart: ``"nearest_bev"`` snaps every anchor to 0 or
    90 degrees, so it only works with anchors at those headings (anchors at 45 degrees would copy the 0 degree
    ones' targets); use ``"rotated"`` for any other set."""
    if matching not in MATCHINGS:
        raise ValueError(f"unknown matching {matching!r}; expected one of {MATCHINGS}")
    if matching == "nearest_bev":
        off_axis = [r for r in anchor_rotations if abs(math.sin(2 * float(r))) > 1e-6]
        if off_axis:
            raise ValueError(f"matching='nearest_bev' snaps anchors to 0/90 degrees, but anchor_rotations has {off_axis} "
                             "(radians); set matching='rotated' (model.matching=rotated) for anchors at other headings")


def aligned_iou(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """IoU of axis-aligned rectangles: a (..., N, 4), b (..., M, 4) -> (..., N, M)."""
    a, b = a.unsqueeze(-2), b.unsqueeze(-3)
    iw = (torch.minimum(a[..., 2], b[..., 2]) - torch.maximum(a[..., 0], b[..., 0])).clamp_min(0)
    ih = (torch.minimum(a[..., 3], b[..., 3]) - torch.maximum(a[..., 1], b[..., 1])).clamp_min(0)
    inter = iw * ih
    area_a = (a[..., 2] - a[..., 0]) * (a[..., 3] - a[..., 1])
    area_b = (b[..., 2] - b[..., 0]) * (b[..., 3] - b[..., 1])
    return inter / (area_a + area_b - inter).clamp_min(1e-12)


def direction_target(yaw: torch.Tensor, num_bins: int = 2, dir_offset: float = 0.0) -> torch.Tensor:
    """Direction bin of a yaw (radians): ``floor(limit_period(yaw - offset, 0, 2pi) / (2pi / num_bins))``, int64."""
    rot = limit_period(yaw - dir_offset, 0.0, 2 * math.pi)
    return torch.floor(rot / (2 * math.pi / num_bins)).long().clamp(0, num_bins - 1)


def assign_targets(
    anchors: torch.Tensor,
    gt_boxes: Sequence[torch.Tensor],
    matched_threshold: float = 0.6,
    unmatched_threshold: float = 0.45,
    num_dir_bins: int = 2,
    dir_offset: float = 0.0,
    matching: str = "nearest_bev",
) -> dict[str, torch.Tensor]:
    """Assign every anchor to a GT box or to background.

    Similarity (``matching``): ``"nearest_bev"``, the axis-aligned BEV IoU of anchors and GT boxes, both
    snapped to 0/90° (:func:`nearest_bev_aabb`, SECOND); ``"rotated"``, the BEV IoU of the rotated rectangles
    (:func:`lc_active.geometry.iou.bev_iou`, one sample at a time). Per anchor: best IoU ``>= matched_threshold`` -> positive (label 1),
    ``< unmatched_threshold`` -> negative (0), otherwise ignored (-1). Each GT's best anchor(s)
    (all ties, if that IoU is > 0) are forced positive and take their own best GT (SECOND's rule).
    No sampling. Vectorised over the batch by padding GT lists to the longest one (no Python loop).

    Args:
        anchors: (A, 7) ego anchors (e.g. the model's ``anchors.view(-1, 7)``).
        gt_boxes: B tensors (M_b, 7) ego boxes; ``M_b = 0`` is allowed (all anchors negative).
            Rows with a non-finite value or a non-positive size are ignored.
    Returns dict of
        ``labels`` (B, A) int64 in {-1, 0, 1}; ``reg_targets`` (B, A, 7) box-coder targets (zeros where not
        positive); ``dir_targets`` (B, A) int64 direction bin of the matched GT yaw; ``matched_gt`` (B, A)
        int64 index into that sample's GT list (-1 where not positive); ``anchor_iou`` (B, A) each anchor's best
        IoU with a GT box (-1 where the sample has none).
    """
    device, dtype = anchors.device, anchors.dtype
    bsz, a = len(gt_boxes), anchors.shape[0]
    m = max([int(g.shape[0]) for g in gt_boxes] + [1])
    gt = torch.zeros((bsz, m, 7), device=device, dtype=dtype)
    valid = torch.zeros((bsz, m), device=device, dtype=torch.bool)
    for i, g in enumerate(gt_boxes):  # B small copies, not a hot loop
        if g.shape[0]:
            g = g.to(device=device, dtype=dtype).reshape(-1, 7)
            gt[i, : g.shape[0]] = torch.nan_to_num(g)
            valid[i, : g.shape[0]] = torch.isfinite(g).all(1) & (g[:, 3:6] > 0).all(1)
    gt[~valid] = torch.tensor([0, 0, 0, 1, 1, 1, 0], device=device, dtype=dtype)  # harmless filler

    if matching == "nearest_bev":
        iou = aligned_iou(nearest_bev_aabb(anchors).unsqueeze(0), nearest_bev_aabb(gt))  # (B, A, M)
    elif matching == "rotated":
        iou = torch.stack([bev_iou(anchors, gt[i]) for i in range(bsz)])  # (B, A, M); B small
    else:
        raise ValueError(f"unknown matching {matching!r}; expected one of {MATCHINGS}")
    iou = iou.masked_fill(~valid.unsqueeze(1), -1.0)
    anchor_best, anchor_gt = iou.max(dim=2)  # (B, A)
    gt_best = iou.max(dim=1).values  # (B, M)
    forced = ((iou == gt_best.unsqueeze(1)) & (gt_best > 0).unsqueeze(1) & valid.unsqueeze(1)).any(dim=2)  # (B, A)

    labels = torch.full((bsz, a), -1, dtype=torch.long, device=device)
    labels[anchor_best < unmatched_threshold] = 0
    pos = (anchor_best >= matched_threshold) | forced
    labels[pos] = 1

    matched = torch.gather(gt, 1, anchor_gt.unsqueeze(-1).expand(bsz, a, 7))  # (B, A, 7)
    reg = encode_boxes(matched, anchors.unsqueeze(0).expand(bsz, a, 7))
    reg = torch.where(pos.unsqueeze(-1), reg, torch.zeros_like(reg))
    dirs = direction_target(matched[..., 6], num_dir_bins, dir_offset)
    return {
        "labels": labels,
        "reg_targets": reg,
        "dir_targets": torch.where(pos, dirs, torch.zeros_like(dirs)),
        "matched_gt": torch.where(pos, anchor_gt, torch.full_like(anchor_gt, -1)),
        "anchor_iou": anchor_best,
    }


def cell_targets(labels: torch.Tensor, anchor_iou: torch.Tensor, num_rotations: int) -> tuple[torch.Tensor, torch.Tensor]:
    """Targets of a class head that scores a cell apart from its heading (``class_head="heading"``).

    Args: ``labels`` (B, A) and ``anchor_iou`` (B, A) from :func:`assign_targets`, anchors flattened in (R, NY, NX) order.
    Returns ``cell_labels`` (B, NY*NX) int64: 1 where any of the cell's anchors is positive, 0 where all are negative,
    -1 (ignored) otherwise; ``heading_targets`` (B, NY*NX) int64: the index of the cell's positive anchor of highest IoU
    (0 where the cell is not positive).
    """
    bsz = labels.shape[0]
    labels = labels.view(bsz, num_rotations, -1)
    positive = labels == 1
    cell = torch.where(positive.any(1), 1, torch.where((labels == 0).all(1), 0, -1))
    iou = anchor_iou.view(bsz, num_rotations, -1).masked_fill(~positive, -2.0)
    return cell, torch.where(cell == 1, iou.argmax(1), torch.zeros_like(cell))


def regressed_positives(matched_gt: torch.Tensor, gt_boxes: Sequence[torch.Tensor], points: torch.Tensor,
                        min_points: int, margin_m: float = POINT_MARGIN_M) -> torch.Tensor:
    """(B, A) bool: the positive anchors whose GT box holds at least ``min_points`` points of the input cloud.

    Args:
        matched_gt: (B, A) int64, each anchor's GT index in its sample's list, -1 where not positive
            (``assign_targets``).
        gt_boxes: B tensors (M_b, 7) ego boxes, as given to ``assign_targets``.
        points: (P, 5+) the input cloud ``(batch_index, x, y, z, ...)`` ego (every source: LiDAR and curtains).
        min_points: the fewest points a box must hold; margin_m: its growth on every side (m).
    """
    bsz = matched_gt.shape[0]
    m = max([int(g.shape[0]) for g in gt_boxes] + [1])
    held = torch.zeros((bsz, m + 1), dtype=torch.bool, device=matched_gt.device)  # column m: "no GT" (index -1)
    for b, g in enumerate(gt_boxes):  # B small per-sample counts, not a hot loop
        if g.shape[0]:
            g = g.to(points.device, points.dtype).reshape(-1, 7)
            counts = points_in_boxes(points[points[:, 0] == b, 1:4], torch.nan_to_num(g), margin_m).sum(0)
            held[b, : g.shape[0]] = (counts >= min_points).to(held.device)
    index = torch.where(matched_gt >= 0, matched_gt, torch.full_like(matched_gt, m))
    return torch.gather(held, 1, index)
