"""Platt scaling of the detector's per-anchor probabilities, for the planner's map.

The detector's classification head is trained with focal loss, which does not give calibrated probabilities:
on the synthetic main job every background anchor keeps ``p = sigmoid(logit)`` near 0.015 although only
0.064 % of the anchors in view hold a car, so its entropy (>= 0.07 bits) never falls to the prior's (0.0077
bits) and the visibility utility's floor (:mod:`lc_active.visibility`) never binds. Platt scaling fits

    p = sigmoid(scale * logit + bias)

by minimising the mean binary cross-entropy against the anchors' training labels (the detector's own target
assignment: positive = matched to a GT car, negative = background, ignored anchors dropped) on the
validation split (``benchmarks/calibration.py``). With ``calibration: {scale, bias}`` in the configuration the
loop (:class:`lc_active.active.ActivePerception`) computes the planner's entropy map from the calibrated
logits; the detections, their scores and so the AP are untouched. ``scale > 0`` keeps the order of the
scores (a monotone recalibration).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import torch

from lc_active.errors import ConfigurationError

__all__ = ["fit_platt", "bce", "reliability", "as_calibration", "apply_calibration", "anchors_in_view",
           "collect_anchor_logits"]


def _check_pairs(logits: torch.Tensor, labels: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    logits, labels = torch.as_tensor(logits).reshape(-1), torch.as_tensor(labels).reshape(-1)
    if logits.numel() != labels.numel():
        raise ValueError(f"got {logits.numel()} logits and {labels.numel()} labels")
    if logits.numel() == 0:
        raise ValueError("no (logit, label) pairs to calibrate on")
    if not torch.isfinite(logits).all():
        raise ValueError("logits must be finite")
    if not ((labels == 0) | (labels == 1)).all():
        raise ValueError("labels must be 0 or 1 (drop ignored anchors, label -1, first)")
    return logits.double(), labels.double()


def bce(logits: torch.Tensor, labels: torch.Tensor, scale: float = 1.0, bias: float = 0.0) -> float:
    """Mean binary cross-entropy (nats) of ``sigmoid(scale * logits + bias)`` against ``labels`` in {0, 1}."""
    x, y = _check_pairs(logits, labels)
    z = scale * x + bias
    return float((torch.nn.functional.softplus(z) - y * z).mean())


def fit_platt(logits: torch.Tensor, labels: torch.Tensor, max_iter: int = 100) -> tuple[float, float]:
    """``(scale, bias)`` minimising the mean BCE of ``sigmoid(scale * logit + bias)`` against ``labels``.

    Newton's method with a backtracking line search in float64 on the convex two-parameter problem, started
    at the identity ``(1, 0)``; it stops when the Newton decrement ``g^T H^-1 g`` falls below 1e-20.

    Args:
        logits: (N,) the detector's logits.
        labels: (N,) 0 or 1, both present.
    Raises:
        ValueError: empty or mismatched input, non-finite logits, labels outside {0, 1}, a single class (no
            optimum: the bias would run to infinity), all logits equal, or labels the logits separate (the
            scale would run to infinity), or no convergence within ``max_iter``.
    """
    x, y = _check_pairs(logits, labels)
    n_pos = int(y.sum())
    if n_pos in (0, y.numel()):
        raise ValueError(f"Platt scaling needs both classes; got {n_pos} positives among {y.numel()} labels")
    pos, neg = x[y == 1], x[y == 0]
    if float(x.min()) == float(x.max()):
        raise ValueError("all logits are equal: the scale is not identifiable")
    if pos.min() >= neg.max() or neg.min() >= pos.max():
        raise ValueError("the logits separate the labels (every positive on one side of every negative): "
                         "the BCE has no finite optimum (the scale would run to infinity)")
    w = torch.tensor([1.0, 0.0], dtype=torch.float64)

    def loss(w: torch.Tensor) -> float:
        z = w[0] * x + w[1]
        return float((torch.nn.functional.softplus(z) - y * z).mean())

    current = loss(w)
    for _ in range(max_iter):
        p = torch.sigmoid(w[0] * x + w[1])
        r, v = p - y, p * (1 - p)
        grad = torch.stack(((r * x).mean(), r.mean()))
        hess = torch.stack((torch.stack(((v * x * x).mean(), (v * x).mean())),
                            torch.stack(((v * x).mean(), v.mean()))))
        step = torch.linalg.solve(hess, grad)
        decrement = float(grad @ step)
        if decrement < 1e-20:
            return float(w[0]), float(w[1])
        t = 1.0
        while t > 1e-10:  # backtracking (Armijo): Newton's full step can overshoot far from the optimum
            trial = loss(w - t * step)
            if trial <= current - 0.25 * t * decrement:
                break
            t *= 0.5
        w, current = w - t * step, trial
    raise ValueError(f"Platt scaling did not converge in {max_iter} Newton steps (at scale {float(w[0]):.3g}, bias {float(w[1]):.3g})")


def reliability(probs: torch.Tensor, labels: torch.Tensor, edges: Sequence[float]) -> list[tuple[float, float, int, float, float]]:
    """Reliability table: per probability bin ``[lo, hi)`` (the last bin includes 1) ``(lo, hi, count, mean
    predicted p, observed positive rate)``; empty bins have NaN means."""
    probs, labels = probs.reshape(-1).double(), labels.reshape(-1).double()
    rows = []
    for k, (lo, hi) in enumerate(zip(edges[:-1], edges[1:])):
        inside = (probs >= lo) & ((probs < hi) if k < len(edges) - 2 else (probs <= hi))
        n = int(inside.sum())
        rows.append((float(lo), float(hi), n, float(probs[inside].mean()) if n else math.nan,
                     float(labels[inside].mean()) if n else math.nan))
    return rows


def as_calibration(value) -> tuple[float, float] | None:
    """The configuration's ``calibration``: ``None`` (the paper's raw sigmoid) or ``{scale, bias}`` (a mapping,
    or a ``(scale, bias)`` pair) -> ``None`` or ``(scale, bias)`` floats; raises
    :class:`~lc_active.errors.ConfigurationError` unless both are finite numbers and ``scale > 0``."""
    if value is None:
        return None
    if isinstance(value, Mapping):
        if set(value.keys()) != {"scale", "bias"}:
            raise ConfigurationError(f"calibration must be null or {{scale: S, bias: B}}, got keys {sorted(value.keys())}")
        value = (value["scale"], value["bias"])
    try:
        scale, bias = (float(v) for v in value)
    except (TypeError, ValueError):
        raise ConfigurationError(f"calibration must be null or {{scale: S, bias: B}} with numbers, got {value!r}") from None
    if not (math.isfinite(scale) and math.isfinite(bias)):
        raise ConfigurationError(f"calibration scale and bias must be finite, got scale={scale}, bias={bias}")
    if scale <= 0:
        raise ConfigurationError(
            f"calibration scale must be > 0 (a positive scale keeps the order of the detector's scores), got {scale}; "
            "fit it with `python benchmarks/calibration.py --ckpt CKPT`"
        )
    return scale, bias


def apply_calibration(cls_logits: torch.Tensor, calibration: tuple[float, float] | None) -> torch.Tensor:
    """``scale * cls_logits + bias`` (any shape), or ``cls_logits`` itself when ``calibration`` is None."""
    if calibration is None:
        return cls_logits
    scale, bias = calibration
    return cls_logits * scale + bias


def anchors_in_view(anchors: torch.Tensor, camera) -> torch.Tensor:
    """(A,) bool: anchors (A, 7) ego whose centre lies ahead of the camera inside its horizontal field of view
    (the rule of ``benchmarks/prior_occupancy.py``, which measured p0 on the same anchors)."""
    half_fov = math.atan2(camera.width / 2, camera.fx)
    return (anchors[:, 0] > 0) & (torch.atan2(anchors[:, 1].abs(), anchors[:, 0]) <= half_fov)


@torch.no_grad()
def collect_anchor_logits(loop, detector, dataset, frames: int, num_curtains: int, classes: Sequence[str] = ("Car",),
                          batch_size: int = 4, in_view: bool = True, seed: int = 0) -> tuple[torch.Tensor, torch.Tensor]:
    """(logit, label) pairs of the detector's anchors on the first ``frames`` scenes of ``dataset``.

    Runs ``loop`` (:class:`~lc_active.active.ActivePerception`, its own planner) for ``num_curtains``
    curtains and, on the cloud after each of 0..num_curtains curtains, runs the detector (eval mode) and labels
    every anchor with the detector's training target assignment (``assign_targets``, the model's
    ``assign_cfg``); ignored anchors (label -1) are dropped, and with ``in_view`` also the anchors outside the
    camera's field of view. ``cls_logits`` (B, R, NY, NX) flattens in the order of ``anchors`` (R, NY, NX, 7).

    Returns:
        ``(logits (N,) float32, labels (N,) int64 in {0, 1})``.
    """
    from lc_active.data.scene import collate_scenes
    from lc_active.lit_module import training_targets
    from lc_active.models.second.targets import assign_targets

    anchors = detector.anchors.reshape(-1, 7)
    was_training = detector.training
    detector.eval()
    gen = torch.Generator().manual_seed(seed)
    logits, labels = [], []
    n = min(frames, len(dataset))
    try:
        for start in range(0, n, batch_size):
            scenes = collate_scenes([dataset[i] for i in range(start, min(start + batch_size, n))])
            keep = anchors_in_view(anchors, scenes.camera) if in_view else torch.ones(len(anchors), dtype=torch.bool)
            target = assign_targets(anchors, training_targets(scenes.boxes, scenes.names, tuple(classes)), **detector.assign_cfg)["labels"]
            steps = loop.run(detector, scenes.depth, scenes.camera, num_curtains, detect_every_step=False,
                             generator=gen, scenes=scenes)
            for step in steps:
                cls = detector(step.points, len(scenes))["cls_logits"]  # (B, R, NY, NX)
                flat = cls.reshape(len(scenes), -1)
                use = (target >= 0) & keep.unsqueeze(0)
                logits.append(flat[use].float().cpu())
                labels.append(target[use].cpu())
    finally:
        detector.train(was_training)
    return torch.cat(logits), torch.cat(labels)
