"""SECOND's losses: sigmoid focal classification, smooth-L1 with sin-encoded angle, direction CE.

Normalisation (``NormByNumPositives``): per sample, every weight is divided by that sample's number of
positive anchors (clamped to >= 1); the weighted sums are then divided by the batch size.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F

__all__ = ["sigmoid_focal_loss", "smooth_l1", "add_sin_difference", "second_loss"]


def sigmoid_focal_loss(logits: torch.Tensor, targets: torch.Tensor, alpha: float = 0.25, gamma: float = 2.0) -> torch.Tensor:
    """Element-wise focal loss (Lin et al. 2017), same shape as ``logits``.

    ``p = sigmoid(x)``, ``p_t = t p + (1 - t)(1 - p)``, ``alpha_t = t alpha + (1 - t)(1 - alpha)``:
    ``FL = -alpha_t (1 - p_t)^gamma log(p_t)``; ``log p_t`` is computed as ``-BCE_with_logits`` (stable).
    """
    ce = F.binary_cross_entropy_with_logits(logits, targets, reduction="none")
    p = torch.sigmoid(logits)
    p_t = targets * p + (1 - targets) * (1 - p)
    alpha_t = targets * alpha + (1 - targets) * (1 - alpha)
    return alpha_t * (1 - p_t).pow(gamma) * ce


def smooth_l1(diff: torch.Tensor, sigma: float = 3.0) -> torch.Tensor:
    """Element-wise smooth-L1 with SECOND's sigma: ``0.5 (sigma d)^2`` if ``|d| < 1/sigma^2`` else ``|d| - 0.5/sigma^2``."""
    s2 = sigma * sigma
    ad = diff.abs()
    return torch.where(ad < 1.0 / s2, 0.5 * s2 * ad * ad, ad - 0.5 / s2)


def add_sin_difference(preds: torch.Tensor, targets: torch.Tensor, dim: int = 6) -> tuple[torch.Tensor, torch.Tensor]:
    """Replace the angle residuals so that ``pred' - target' = sin(pred - target)``:
    ``pred' = sin(p) cos(t)``, ``target' = cos(p) sin(t)`` (SECOND ``encode_rad_error_by_sin``)."""
    p, t = preds[..., dim : dim + 1], targets[..., dim : dim + 1]
    ps, ts = torch.sin(p) * torch.cos(t), torch.cos(p) * torch.sin(t)
    return (
        torch.cat((preds[..., :dim], ps, preds[..., dim + 1 :]), dim=-1),
        torch.cat((targets[..., :dim], ts, targets[..., dim + 1 :]), dim=-1),
    )


def second_loss(
    cls_logits: torch.Tensor,
    box_preds: torch.Tensor,
    dir_logits: torch.Tensor,
    labels: torch.Tensor,
    reg_targets: torch.Tensor,
    dir_targets: torch.Tensor,
    focal_alpha: float = 0.25,
    focal_gamma: float = 2.0,
    cls_weight: float = 1.0,
    smooth_l1_sigma: float = 3.0,
    loc_weight: float = 2.0,
    dir_weight: float = 0.2,
    regress: torch.Tensor | None = None,
    cls_labels: torch.Tensor | None = None,
    heading_logits: torch.Tensor | None = None,
    heading_targets: torch.Tensor | None = None,
) -> dict[str, torch.Tensor]:
    """Total SECOND loss.

    Args (A = anchors per sample, flattened in (R, NY, NX) order):
        cls_logits (B, A); box_preds (B, A, 7); dir_logits (B, A, n_bins);
        labels (B, A) in {-1 ignore, 0 negative, 1 positive}; reg_targets (B, A, 7); dir_targets (B, A) int64.
        regress: (B, A) bool, the positives whose box residuals and direction are trained (``None``: all of them,
            SECOND). The others keep their classification target; every weight is still divided by the number of
            all positives, so a regressed anchor weighs what it weighs in SECOND.
        cls_labels: (B, C) in {-1, 0, 1}, the targets of ``cls_logits`` (B, C) when they are not the anchors' (a class
            head that scores cells, ``cell_targets``); its focal loss is then divided by the positive cells.
        heading_logits (B, R, C) and heading_targets (B, C) int64, with ``cls_labels``: a softmax cross-entropy on the
            heading of each positive cell, weighted and normalised as the focal loss's positives (term ``heading``).
    Returns dict of scalars: ``loss`` = cls_weight * (cls + heading) + loc_weight * loc + dir_weight * dir, and the
    unweighted ``cls``, ``loc``, ``dir`` (and ``heading``) terms (each already normalised by positives and batch size).
    """
    bsz = cls_logits.shape[0]
    pos = (labels == 1).to(cls_logits.dtype)
    reg_w = pos / pos.sum(dim=1, keepdim=True).clamp_min(1.0)
    if regress is not None:
        reg_w = reg_w * regress.to(reg_w.dtype)
    cls_labels = labels if cls_labels is None else cls_labels
    cls_pos = (cls_labels == 1).to(cls_logits.dtype)
    cls_norm = cls_pos.sum(dim=1, keepdim=True).clamp_min(1.0)  # (B, 1)
    cls_w = (cls_labels >= 0).to(cls_logits.dtype) / cls_norm

    cls = (sigmoid_focal_loss(cls_logits, cls_pos, focal_alpha, focal_gamma) * cls_w).sum() / bsz
    bp, bt = add_sin_difference(box_preds, reg_targets)
    loc = (smooth_l1(bp - bt, smooth_l1_sigma).sum(-1) * reg_w).sum() / bsz
    ce = F.cross_entropy(dir_logits.reshape(-1, dir_logits.shape[-1]), dir_targets.reshape(-1), reduction="none")
    dirl = (ce.view_as(reg_w) * reg_w).sum() / bsz
    total = cls_weight * cls + loc_weight * loc + dir_weight * dirl
    out = {"cls": cls.detach(), "loc": loc.detach(), "dir": dirl.detach()}
    if heading_logits is not None:
        heading = (F.cross_entropy(heading_logits, heading_targets, reduction="none") * cls_pos / cls_norm).sum() / bsz
        total = total + cls_weight * heading
        out["heading"] = heading.detach()
    return {"loss": total, **out}
