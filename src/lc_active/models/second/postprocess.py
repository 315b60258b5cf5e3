"""Decoding, rotated BEV NMS, score threshold and centre-range filter (SECOND's ``predict``)."""

from __future__ import annotations

import math
from typing import Callable, Sequence

import torch

from ...geometry.frames import wrap_angle
from .box_coder import decode_boxes
from .targets import limit_period

__all__ = ["nms_from_iou", "rotated_nms", "decode_predictions"]


def nms_from_iou(iou: torch.Tensor, iou_threshold: float) -> torch.Tensor:
    """Greedy NMS keep mask for boxes already sorted by descending score, from their (K, K) IoU matrix.

    Greedy NMS keeps box j iff no *kept* earlier box i < j has ``iou[i, j] > iou_threshold``. That
    rule has exactly one solution (by induction on j), so we iterate the vectorised update
    ``keep_j = not any_i (keep_i and S_ij)`` from "keep all" until it stops changing: after t rounds the
    first t entries are final, so it ends in at most K rounds, usually in a handful (the length of
    the longest suppression chain). No Python loop over boxes. Returns (K,) bool.
    """
    k = iou.shape[0]
    s = torch.triu(iou > iou_threshold, diagonal=1)  # S_ij: earlier i suppresses later j
    keep = torch.ones(k, dtype=torch.bool, device=iou.device)
    for _ in range(k + 1):
        new = ~(s & keep.unsqueeze(1)).any(dim=0)
        if torch.equal(new, keep):
            break
        keep = new
    return keep


def rotated_nms(
    boxes: torch.Tensor,
    scores: torch.Tensor,
    iou_threshold: float,
    iou_fn: Callable[[torch.Tensor, torch.Tensor], torch.Tensor] | None = None,
) -> torch.Tensor:
    """Rotated BEV NMS: boxes (K, 7) ego, scores (K,) -> kept indices (D,) int64, by descending score.

    ``iou_fn(a (N,7), b (M,7)) -> (N, M)`` defaults to :func:`lc_active.geometry.iou.bev_iou`
    (exact rotated BEV IoU).
    """
    if boxes.shape[0] == 0:
        return torch.zeros((0,), dtype=torch.long, device=boxes.device)
    if iou_fn is None:
        from ...geometry.iou import bev_iou as iou_fn  # noqa: N813  (owned by geometry; imported lazily)
    order = torch.argsort(scores, descending=True)
    b = boxes[order]
    keep = nms_from_iou(iou_fn(b, b), iou_threshold)
    return order[keep]


def decode_predictions(
    cls_logits: torch.Tensor,
    box_preds: torch.Tensor,
    dir_logits: torch.Tensor,
    anchors: torch.Tensor,
    score_threshold: float = 0.3,
    nms_iou_threshold: float = 0.01,
    nms_pre_max: int = 1000,
    nms_post_max: int = 100,
    post_center_range: Sequence[float] | None = (0.0, -40.0, -2.2, 70.4, 40.0, 0.8),
    dir_offset: float = 0.0,
    dir_limit_offset: float = 0.0,
    iou_fn: Callable[[torch.Tensor, torch.Tensor], torch.Tensor] | None = None,
) -> list[dict[str, torch.Tensor]]:
    """Head outputs -> detections per sample.

    Args:
        cls_logits (B, R, NY, NX); box_preds (B, R, NY, NX, 7); dir_logits (B, R, NY, NX, 2);
        anchors (R, NY, NX, 7) ego.
    Steps per sample (a loop over the B samples; everything inside is vectorised): sigmoid scores;
    keep ``score >= score_threshold``; top ``nms_pre_max`` by score; decode; direction fix-up
    ``yaw = limit_period(yaw - offset, dir_limit_offset, pi) + offset + pi * dir_bin`` (then wrapped to
    [-pi, pi)); rotated NMS at ``nms_iou_threshold``; first ``nms_post_max``; keep centres inside
    ``post_center_range`` ``[x_min, y_min, z_min, x_max, y_max, z_max]``.
    Returns B dicts with ``boxes`` (D, 7) ego ``(x, y, z, l, w, h, yaw)``, ``scores`` (D,) in [0, 1], D >= 0,
    sorted by descending score.
    """
    bsz = cls_logits.shape[0]
    scores_all = torch.sigmoid(cls_logits.detach()).reshape(bsz, -1)
    boxes_all = box_preds.detach().reshape(bsz, -1, 7)
    dirs_all = dir_logits.detach().reshape(bsz, -1, dir_logits.shape[-1]).argmax(-1)
    anc = anchors.reshape(-1, 7)
    out = []
    for i in range(bsz):
        sc = scores_all[i]
        idx = torch.nonzero(sc >= score_threshold).squeeze(1)
        if idx.numel() > nms_pre_max:
            idx = idx[torch.topk(sc[idx], nms_pre_max).indices]
        bx = decode_boxes(boxes_all[i, idx], anc[idx])
        yaw = limit_period(bx[:, 6] - dir_offset, dir_limit_offset, math.pi) + dir_offset + math.pi * dirs_all[i, idx].to(bx.dtype)
        bx = torch.cat((bx[:, :6], wrap_angle(yaw).unsqueeze(1)), dim=1)
        ok = torch.isfinite(bx).all(1) & (bx[:, 3:6] > 0).all(1)
        bx, s = bx[ok], sc[idx][ok]
        keep = rotated_nms(bx, s, nms_iou_threshold, iou_fn)[:nms_post_max]
        bx, s = bx[keep], s[keep]
        if post_center_range is not None:
            r = torch.tensor([float(v) for v in post_center_range], device=bx.device, dtype=bx.dtype)
            inside = ((bx[:, :3] >= r[:3]) & (bx[:, :3] <= r[3:])).all(1)
            bx, s = bx[inside], s[inside]
        out.append({"boxes": bx, "scores": s})
    return out
