"""A learned map of the detector's own errors, for the planner (issue 23: aim the first curtain where the detector errs).

The error oracle (``planner=oracle_errors``, :class:`lc_active.planning.oracle.ErrorOraclePlanner`) places the
curtain through the detector's current errors, read from ground truth: the GT cars no detection matches at 3D IoU >
0.7 and the detections that match no GT car. On the schedule's models it gains +8.7 from one curtain where the DP on
the entropy gains +1.4 (``results/findability.md``). Entropy measures how unsure the classifier is, not where a
curtain would correct it: a car detected confidently with a poor box, or a confident false positive, has low
entropy.

This module learns the oracle's map instead (the idea of predicting one's own loss to choose what to sense next:
Yoo and Kweon, *Learning Loss for Active Learning*, CVPR 2019). An error head on the detector's BEV features
(``SECOND(error_head=True)``: on detached features, so the detector itself trains as before) predicts, per anchor-grid
cell, the probability that the cell lies in the bird's-eye footprint of an error of the detections made from the same
cloud. Its target (:func:`error_target_map`) is built at every training step from those detections and the ground
truth with the error oracle's own rule (:func:`lc_active.planning.oracle.detection_errors`). At test no ground truth is
read: ``utility=errors`` gives the planner ``sigmoid(error_logits)`` (:func:`error_probability_map`), so the DP places
the curtain that crosses the most expected error cells.
"""

from __future__ import annotations

from typing import Sequence

import torch
import torch.nn.functional as F

from lc_active.geometry.boxes import points_in_boxes
from lc_active.planning.oracle import detection_errors

__all__ = ["error_split", "error_boxes", "error_target_map", "error_loss", "error_probability_map"]

#: Growth (m) of every error footprint: half the CPU preset's 0.64 m anchor spacing, so that a footprint covers the
#: cells its outline crosses, not only those whose centres it holds.
FOOTPRINT_MARGIN_M = 0.32


def error_split(detections: Sequence[dict], gt_boxes: Sequence[torch.Tensor], neutral_boxes: Sequence[torch.Tensor] | None = None,
                score_threshold: float = 0.3, match_iou: float = 0.7) -> tuple[list[torch.Tensor], list[torch.Tensor]]:
    """Per sample, the detector's errors as float64 ego boxes: ``(missed, false_positives)``, B tensors (G_b, 7) of the
    missed GT cars and B tensors (F_b, 7) of the false-positive detections.

    Args:
        detections: B dicts with ``boxes`` (D, 7) ego and ``scores`` (D,) (``SECOND.predict``).
        gt_boxes: B tensors (G, 7) ego boxes of the trained classes; neutral_boxes: B tensors (G', 7) of the neutral
            classes (KITTI: ``Van`` for ``Car``), or ``None``.
        score_threshold, match_iou: as the error oracle's (``conf/planner/oracle_errors.yaml``): detections below the
            threshold do not count; "detected" is 3D IoU > ``match_iou``.
    """
    if len(detections) != len(gt_boxes):
        raise ValueError(f"{len(detections)} detection sets for {len(gt_boxes)} GT lists")
    missed_cars, false_positives = [], []
    for b, det in enumerate(detections):  # a loop over the batch's samples; each is vectorised
        dets = det["boxes"].detach().to(torch.float64).reshape(-1, 7)
        gts = gt_boxes[b].to(dets.device, torch.float64).reshape(-1, 7)
        neutral = None if neutral_boxes is None else neutral_boxes[b]
        missed, fp, _ = detection_errors(dets, det["scores"].detach(), gts, neutral, score_threshold, match_iou, "3d")
        missed_cars.append(gts[missed])
        false_positives.append(dets[fp])
    return missed_cars, false_positives


def error_boxes(detections: Sequence[dict], gt_boxes: Sequence[torch.Tensor], neutral_boxes: Sequence[torch.Tensor] | None = None,
                score_threshold: float = 0.3, match_iou: float = 0.7) -> list[torch.Tensor]:
    """Per sample, the ego boxes (M_b, 7) of the detector's errors: the missed GT cars, then the false positives
    (:func:`error_split`, same arguments)."""
    missed, fps = error_split(detections, gt_boxes, neutral_boxes, score_threshold, match_iou)
    return [torch.cat(pair) for pair in zip(missed, fps)]


def error_target_map(boxes: Sequence[torch.Tensor], anchors: torch.Tensor, margin_m: float = FOOTPRINT_MARGIN_M) -> torch.Tensor:
    """(B, NY, NX) float {0, 1}: 1 where the anchor-grid cell's centre lies in the bird's-eye footprint (grown by
    ``margin_m``) of one of its sample's ``boxes`` (B tensors (M_b, 7) ego). ``anchors``: the detector's (R, NY, NX, 7)
    ego anchors; only the centres' x, y of the first rotation are read (rows ego y, columns ego x)."""
    centres = anchors[0, ..., :2].reshape(-1, 2)  # (NY * NX, 2) ego x, y
    cells = torch.cat((centres, torch.zeros_like(centres[:, :1])), dim=1).to(torch.float64)
    ny, nx = anchors.shape[1:3]
    maps = []
    for b in boxes:
        b = b.to(cells.device, torch.float64).reshape(-1, 7)
        if b.shape[0] == 0:
            maps.append(torch.zeros(ny * nx, dtype=anchors.dtype, device=anchors.device))
            continue
        footprint = b.clone()
        footprint[:, 2], footprint[:, 5] = 0.0, 2.0  # every height: the footprint only
        maps.append(points_in_boxes(cells, footprint, margin_m).any(1).to(anchors.dtype))
    return torch.stack(maps).view(len(boxes), ny, nx)


def error_loss(error_logits: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    """Mean binary cross-entropy of the error head's logits (B, NY, NX) against the target map (B, NY, NX): plain BCE,
    so that ``sigmoid(logit)`` estimates the probability of an error in the cell and the DP's sum over a curtain's
    cells is the expected number of error cells it crosses."""
    if error_logits.shape != target.shape:
        raise ValueError(f"error logits {tuple(error_logits.shape)} and target {tuple(target.shape)} differ")
    return F.binary_cross_entropy_with_logits(error_logits, target.to(error_logits.dtype))


def error_probability_map(outputs: dict) -> torch.Tensor:
    """(B, NY, NX) the predicted error probabilities on the anchor grid (not tracked by autograd), from the detector's
    outputs; a clear error when the detector has no error head."""
    if "error_logits" not in outputs:
        raise ValueError("utility=errors needs a detector with an error head: train it with model.error_head=true "
                         "(conf/experiment/synthetic_gt_schedule_errors.yaml), or use utility=entropy")
    return torch.sigmoid(outputs["error_logits"].detach().float())
