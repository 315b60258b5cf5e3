"""Detector scores -> uncertainty (binary entropy) map on the anchor grid and on the planner's camera grid.

Paper (``docs/original_system.md`` §5.1-5.2): per anchor, ``p = sigmoid(logit)``;
``H(p) = -p log2 p - (1 - p) log2 (1 - p)`` in bits; **mean over the R = 2 anchor rotations** per BEV
cell (``reduce="max"`` is offered as an option). The paper clips ``p`` to ``[1e-5, 1 - 1e-5]``; here the
default ``clip=0`` uses ``0 log 0 = 0`` so that ``H(0) = H(1) = 0`` exactly (pass ``clip=1e-5`` to reproduce
the paper, which changes values by < 2e-4 bits).

The planner can also be given the detector's probabilities themselves (:func:`probability_map`, the expected
number of cars a cell holds) instead of their entropy: entropy is high where the detector is unsure and low on
cars it is sure of, probability is high on every car it has evidence of.

Node utilities on the constraint graph are computed elsewhere (planning); this module stops at the map.
"""

from __future__ import annotations

import math

import torch

from .geometry.bev import BevGrid

__all__ = ["binary_entropy_bits", "entropy_map", "probability_map", "anchor_map_to_camera_grid", "uncertainty_map"]

_LN2 = math.log(2.0)


def binary_entropy_bits(p: torch.Tensor, clip: float = 0.0) -> torch.Tensor:
    """Binary entropy in bits of probabilities ``p`` (any shape, values in [0, 1]); same shape, values in [0, 1].

    ``H(0.5) = 1``, ``H(0) = H(1) = 0``. NaN in -> NaN out.
    """
    if clip > 0:
        p = p.clamp(clip, 1.0 - clip)
    q = 1.0 - p
    return -(torch.xlogy(p, p) + torch.xlogy(q, q)) / _LN2


def _reduce_rotations(values: torch.Tensor, reduce: str) -> torch.Tensor:
    """(B, R, NY, NX) -> (B, NY, NX): mean or max over the R anchor rotations."""
    if reduce == "mean":
        return values.mean(dim=1)
    if reduce == "max":
        return values.amax(dim=1)
    raise ValueError(f"reduce must be 'mean' or 'max', got {reduce!r}")


def entropy_map(cls_logits: torch.Tensor, reduce: str = "mean", clip: float = 0.0) -> torch.Tensor:
    """Per-cell uncertainty on the anchor grid.

    Args:
        cls_logits: (B, R, NY, NX) sigmoid logits (the detector's ``cls_logits``; ego grid, rows = ego y
            increasing, columns = ego x increasing).
        reduce: ``"mean"`` (paper) or ``"max"`` over the R anchor rotations.
    Returns:
        (B, NY, NX) entropy in bits, in [0, 1]. Gradients are not needed by the planner and not tracked.
    """
    if cls_logits.dim() != 4:
        raise ValueError(f"cls_logits must be (B, R, NY, NX); got {tuple(cls_logits.shape)}")
    return _reduce_rotations(binary_entropy_bits(torch.sigmoid(cls_logits.detach().float()), clip), reduce)


def probability_map(cls_logits: torch.Tensor, reduce: str = "mean") -> torch.Tensor:
    """Per-cell car probability on the anchor grid: ``sigmoid(logit)`` (B, R, NY, NX) -> (B, NY, NX) in [0, 1],
    ``"mean"`` or ``"max"`` over the R anchor rotations (as :func:`entropy_map`; not tracked by autograd)."""
    if cls_logits.dim() != 4:
        raise ValueError(f"cls_logits must be (B, R, NY, NX); got {tuple(cls_logits.shape)}")
    return _reduce_rotations(torch.sigmoid(cls_logits.detach().float()), reduce)


def anchor_map_to_camera_grid(values: torch.Tensor, anchors: torch.Tensor) -> tuple[torch.Tensor, BevGrid]:
    """Ego anchor-grid map -> camera-xz map for the planner.

    Args:
        values: (B, NY, NX) on the anchor grid: row j = ego ``y_j`` (increasing, left), column i = ego ``x_i``
            (increasing, forward), the cell centres of ``anchors``.
        anchors: (R, NY, NX, 7) the detector's ``anchors`` buffer (only the x, y of the centres are read;
            they must form a regular grid, as :func:`lc_active.models.second.make_anchors` builds).
    Returns:
        ``(cam_values (B, nx, nz), grid)`` with ``nx = NY``, ``nz = NX`` and ``cam_values[:, a, c] =
        values[:, NY - 1 - a, c]``: camera ``x = -ego y`` (so the ego-y axis is flipped, no transpose is
        needed), camera ``z = ego x``. ``grid`` (:class:`BevGrid`) has ``x0 = -y_{NY-1}``, ``dx = y_1 - y_0``,
        ``z0 = x_0``, ``dz = x_1 - x_0``: cell ``(a, c)`` is centred at camera ``(x0 + a dx, z0 + c dz)``,
        which is ego ``(x_c, y_{NY-1-a})``.
        Paper / CPU presets: 0.4 m cells; paper grid x in [-39.8, 39.8], z in [0.2, 70.2].
    """
    ny, nx = values.shape[-2], values.shape[-1]
    if anchors.shape[1:3] != (ny, nx):
        raise ValueError(f"values grid {(ny, nx)} does not match anchors {tuple(anchors.shape[1:3])}")
    xs = anchors[0, 0, :, 0]  # (NX,) ego x of columns
    ys = anchors[0, :, 0, 1]  # (NY,) ego y of rows
    # spacing from the whole span (in float64), not from one float32 difference, so that x0 + (n-1) dx lands on the last centre
    dx = (float(ys[-1]) - float(ys[0])) / (ny - 1) if ny > 1 else 1.0
    dz = (float(xs[-1]) - float(xs[0])) / (nx - 1) if nx > 1 else 1.0
    grid = BevGrid(x0=-float(ys[-1]), z0=float(xs[0]), dx=dx, dz=dz, nx=ny, nz=nx)
    return values.flip(-2), grid


def uncertainty_map(
    cls_logits: torch.Tensor, anchors: torch.Tensor, reduce: str = "mean", clip: float = 0.0
) -> tuple[torch.Tensor, BevGrid]:
    """``cls_logits`` (B, R, NY, NX) + anchors (R, NY, NX, 7) -> (entropy bits (B, nx, nz) on camera xz, BevGrid)."""
    return anchor_map_to_camera_grid(entropy_map(cls_logits, reduce, clip), anchors)
