"""SECOND (Yan et al. 2018) as used by the light-curtain paper: a fixed sequence of small modules.

    points (P, 5) ──Voxelizer──► voxels ──MeanVFE──► (V, 4) ──SpMiddleFHD──► BEV (B, C, NY, NX)
      ──RPN──► (B, F, NY, NX) ──AnchorHead──► cls (B,R,NY,NX), box (B,R,NY,NX,7), dir (B,R,NY,NX,2)
                              └─(detached)─ErrorHead──► error (B,NY,NX)   (optional, ``error_head=True``)

Frames: ego (x forward, y left, z up, metres, origin at the camera). BEV rows index ego y
(increasing), columns ego x (increasing); anchor ``(r, j, i)`` is ``self.anchors[r, j, i]``.
"""

from __future__ import annotations

import math
from contextlib import contextmanager
from typing import Any, Iterator, Mapping, Sequence

import torch
from torch import nn

from .anchors import make_anchors
from .backbone import RPN, AnchorHead, ErrorHead
from .losses import second_loss
from .middle import SpMiddleFHD
from .postprocess import decode_predictions
from .targets import assign_targets, cell_targets, check_matching, regressed_positives
from .voxelize import MeanVFE, Voxelizer

__all__ = ["SECOND", "one_cpu_thread"]


@contextmanager
def one_cpu_thread(enabled: bool = True) -> Iterator[None]:
    """Run the enclosed torch CPU ops on one intra-op thread (restored afterwards).

    Why the detector needs it: with two or more threads, spconv's CPU rule-book convolutions accumulate
    into shared output rows in a thread-dependent order, so the same cloud gives different features run
    to run (a trained detector's class logits moved by up to 1.26 between identical forwards), and the
    dense convolutions round differently for each thread count. On one thread both are fixed, so the same
    input gives bit-identical detections whatever ``torch.set_num_threads`` the caller chose.
    """
    if not enabled:
        yield
        return
    before = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        yield
    finally:
        torch.set_num_threads(before)


class SECOND(nn.Module):
    """SECOND detector for one class (car) with R anchor rotations per BEV cell.

    Every argument is a plain value; defaults are the paper's (``original_system.md`` §6), so
    ``SECOND()`` is the paper's model. Sizes follow the box convention ``(l, w, h)``: the paper's anchor
    "(w 1.6, l 3.9, h 1.56)" is ``anchor_size_lwh=(3.9, 1.6, 1.56)``.

    Choose ``point_cloud_range`` / ``voxel_size`` so that the grid's x and y sizes are divisible by 8
    (the encoder's total stride); then a BEV cell is exactly 8 voxels wide and anchors sit at cell centres.

    Direction: the target bin is ``floor(limit_period(yaw - dir_offset, 0, 2pi) / pi)`` and decoding is
    ``limit_period(yaw - dir_offset, dir_limit_offset, pi) + dir_offset + pi * bin``; these agree only with
    ``dir_limit_offset = 0`` (bin 0 <-> [0, pi)). The spec lists SECOND's ``direction_limit_offset: 1``,
    which with this target decodes every box pi off (seen in our overfit run), so the default is 0.

    ``class_head="heading"`` scores each BEV cell for a car apart from the car's heading (one objectness sigmoid, a
    softmax over the anchor headings; :class:`.backbone.AnchorHead`); ``"anchors"`` is SECOND's sigmoid per anchor.

    ``error_head=True`` adds :class:`.backbone.ErrorHead` on the RPN's detached features (output ``error_logits``; its
    target and loss are :mod:`lc_active.error_map`'s, computed by the training module); without it the state dict and
    the outputs are the paper's model's.

    ``optim`` is not used by the module: it carries the optimiser/schedule hyper-parameters of the preset
    (see :func:`.optim.build_optimizer`) so that one config file holds the whole paper configuration.
    """

    def __init__(
        self,
        point_cloud_range: Sequence[float] = (0.0, -40.0, -3.0, 70.4, 40.0, 1.0),
        voxel_size: Sequence[float] = (0.05, 0.05, 0.1),
        max_points_per_voxel: int = 5,
        max_voxels_train: int = 17000,
        max_voxels_eval: int = 40000,
        shuffle_points: bool = True,
        num_point_features: int = 4,
        middle_channels: Sequence[int] = (16, 32, 64, 64),
        rpn_filters: int = 128,
        rpn_layers: int = 5,
        rpn_upsample_filters: int = 128,
        anchor_size_lwh: Sequence[float] = (3.9, 1.6, 1.56),
        anchor_z_centre: float = -1.0,
        anchor_rotations: Sequence[float] = (0.0, math.pi / 2),
        matched_threshold: float = 0.6,
        unmatched_threshold: float = 0.45,
        matching: str = "nearest_bev",
        regress_min_points: int = 0,
        class_head: str = "anchors",
        focal_alpha: float = 0.25,
        focal_gamma: float = 2.0,
        cls_weight: float = 1.0,
        smooth_l1_sigma: float = 3.0,
        loc_weight: float = 2.0,
        dir_weight: float = 0.2,
        num_dir_bins: int = 2,
        dir_offset: float = 0.0,
        dir_limit_offset: float = 0.0,
        score_threshold: float = 0.3,
        nms_iou_threshold: float = 0.01,
        nms_pre_max: int = 1000,
        nms_post_max: int = 100,
        post_center_range: Sequence[float] | None = (0.0, -40.0, -2.2, 70.4, 40.0, 0.8),
        error_head: bool = False,
        optim: Mapping[str, Any] | None = None,
    ) -> None:
        super().__init__()
        self.point_cloud_range = [float(v) for v in point_cloud_range]
        self.voxelizer = Voxelizer(point_cloud_range, voxel_size, max_points_per_voxel, max_voxels_train, max_voxels_eval, shuffle_points)
        self.vfe = MeanVFE()
        self.middle = SpMiddleFHD(self.voxelizer.grid_size, num_point_features, middle_channels)
        self.rpn = RPN(self.middle.out_channels, rpn_filters, rpn_layers, rpn_upsample_filters)
        self.num_anchors_per_loc = len(anchor_rotations)
        self.head = AnchorHead(self.rpn.out_channels, self.num_anchors_per_loc, 7, num_dir_bins, class_head=class_head)
        self.error_head = None
        if error_head:  # drawn from a forked generator: the detector's weights and later draws stay those without it
            with torch.random.fork_rng(devices=[]):
                self.error_head = ErrorHead(self.rpn.out_channels)
        anchors = make_anchors(point_cloud_range, self.middle.bev_shape, anchor_size_lwh, anchor_z_centre, anchor_rotations)
        self.register_buffer("anchors", anchors, persistent=False)  # (R, NY, NX, 7) ego
        check_matching(matching, anchor_rotations)
        self.assign_cfg = dict(matched_threshold=matched_threshold, unmatched_threshold=unmatched_threshold,
                               num_dir_bins=num_dir_bins, dir_offset=dir_offset, matching=matching)
        if regress_min_points < 0:
            raise ValueError(f"regress_min_points must be >= 0, got {regress_min_points}")
        self.regress_min_points = int(regress_min_points)
        self.loss_cfg = dict(focal_alpha=focal_alpha, focal_gamma=focal_gamma, cls_weight=cls_weight,
                             smooth_l1_sigma=smooth_l1_sigma, loc_weight=loc_weight, dir_weight=dir_weight)
        self.post_cfg = dict(score_threshold=score_threshold, nms_iou_threshold=nms_iou_threshold,
                             nms_pre_max=nms_pre_max, nms_post_max=nms_post_max,
                             post_center_range=None if post_center_range is None else [float(v) for v in post_center_range],
                             dir_offset=dir_offset, dir_limit_offset=dir_limit_offset)
        self.optim_hparams = dict(optim or {})

    @property
    def anchor_grid_shape(self) -> tuple[int, int, int]:
        """(R, NY, NX)."""
        return tuple(self.anchors.shape[:3])  # type: ignore[return-value]

    def forward(self, points: torch.Tensor, batch_size: int) -> dict[str, torch.Tensor]:
        """Run the detector.

        Args:
            points: (P, 5) float ``(batch_index, x, y, z, feature)`` ego metres, feature in [0, 1]; P may be 0.
                Non-finite rows, out-of-range points and bad batch indices are dropped (see :mod:`.voxelize`).
            batch_size: B >= 1.
        Returns dict:
            ``cls_logits`` (B, R, NY, NX), ``box_preds`` (B, R, NY, NX, 7) box-coder residuals w.r.t.
            ``self.anchors``, ``dir_logits`` (B, R, NY, NX, 2), ``num_voxels`` (B,) int64; with the error head
            also ``error_logits`` (B, NY, NX) (:mod:`lc_active.error_map`).
        """
        if batch_size < 1:
            raise ValueError("batch_size must be >= 1")
        points = points.to(device=self.anchors.device, dtype=self.anchors.dtype)
        with one_cpu_thread(self.anchors.device.type == "cpu"):  # deterministic at any thread count
            vox = self.voxelizer(points, batch_size)
            feats = self.vfe(vox)
            bev = self.middle(feats, vox["voxel_coords"], batch_size)  # (B, C, NY, NX)
            features = self.rpn(bev)
            out = self.head(features)
            if self.error_head is not None:
                out["error_logits"] = self.error_head(features)
        out["num_voxels"] = vox["voxels_per_sample"]
        return out

    def loss(self, outputs: Mapping[str, torch.Tensor], gt_boxes: Sequence[torch.Tensor],
             points: torch.Tensor | None = None) -> dict[str, torch.Tensor]:
        """Training loss. ``gt_boxes``: B tensors (M_b, 7) ego boxes (M_b may be 0); ``points``: the (P, 5) input
        cloud ``(batch_index, x, y, z, feature)`` ego, needed with ``regress_min_points > 0``: a positive anchor's
        box residuals and direction are then trained only where its GT box (grown by ``targets.POINT_MARGIN_M``) holds at
        least that many input points (:func:`regressed_positives`).

        With ``class_head="heading"`` the focal loss is on the cells' objectness (:func:`.targets.cell_targets`) and a
        softmax cross-entropy on the heading of each positive cell (target: its positive anchor of highest IoU) is
        added with ``cls_weight``, both divided by the sample's positive cells (detached term ``heading``;
        :func:`.losses.second_loss`).

        Returns scalars ``loss`` (differentiable) and detached ``cls``, ``loc``, ``dir``, plus ``num_pos`` and
        ``num_regressed``.
        """
        bsz = outputs["cls_logits"].shape[0]
        if len(gt_boxes) != bsz:
            raise ValueError(f"got {len(gt_boxes)} GT lists for a batch of {bsz}")
        t = assign_targets(self.anchors.reshape(-1, 7), gt_boxes, **self.assign_cfg)
        regress = None
        if self.regress_min_points > 0:
            if points is None:
                raise ValueError("regress_min_points > 0 needs the input cloud: call loss(outputs, gt_boxes, points)")
            regress = regressed_positives(t["matched_gt"], gt_boxes, points, self.regress_min_points)
        cells = {}
        if "heading_logits" in outputs:  # class_head="heading": the class head scores cells
            cell_labels, heading_targets = cell_targets(t["labels"], t["anchor_iou"], self.num_anchors_per_loc)
            cells = dict(cls_labels=cell_labels, heading_targets=heading_targets,
                         heading_logits=outputs["heading_logits"].reshape(bsz, self.num_anchors_per_loc, -1))
        out = second_loss(
            outputs["objectness_logits" if cells else "cls_logits"].reshape(bsz, -1),
            outputs["box_preds"].reshape(bsz, -1, 7),
            outputs["dir_logits"].reshape(bsz, -1, outputs["dir_logits"].shape[-1]),
            t["labels"], t["reg_targets"], t["dir_targets"], **self.loss_cfg, regress=regress, **cells,
        )
        out["num_pos"] = (t["labels"] == 1).sum().detach()
        out["num_regressed"] = out["num_pos"] if regress is None else regress.sum().detach()
        return out

    @torch.no_grad()
    def predict(self, outputs: Mapping[str, torch.Tensor]) -> list[dict[str, torch.Tensor]]:
        """Detections per sample: B dicts with ``boxes`` (D, 7) ego and ``scores`` (D,), D >= 0.

        A sample whose cloud gave no voxel (``outputs["num_voxels"] == 0``, e.g. the single beam hit nothing
        in range) has no evidence: it gets no detections, whatever the biases of a trained head would score.
        Its ``cls_logits`` (and so its uncertainty map) stay the network's output on an empty BEV map.
        """
        dets = decode_predictions(outputs["cls_logits"], outputs["box_preds"], outputs["dir_logits"], self.anchors, **self.post_cfg)
        nv = outputs.get("num_voxels")
        if nv is not None:
            for i in torch.nonzero(nv == 0).flatten().tolist():
                dets[i] = {"boxes": dets[i]["boxes"][:0], "scores": dets[i]["scores"][:0]}
        return dets
