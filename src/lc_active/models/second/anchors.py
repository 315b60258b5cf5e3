"""Anchor generation on the detector's BEV feature grid."""

from __future__ import annotations

from typing import Sequence

import torch

__all__ = ["make_anchors"]


def make_anchors(
    point_cloud_range: Sequence[float],
    feature_shape: Sequence[int],
    size_lwh: Sequence[float] = (3.9, 1.6, 1.56),
    z_centre: float = -1.0,
    rotations: Sequence[float] = (0.0, 1.5707963267948966),
    device=None,
    dtype=torch.float32,
) -> torch.Tensor:
    """Anchors (R, NY, NX, 7) ego ``(x, y, z, l, w, h, yaw)``, ordered (rotation, y, x) like the head's outputs.

    Anchor ``(r, j, i)`` sits at the centre of BEV cell ``(j, i)``:
    ``x = x_min + (i + 0.5) * sx``, ``y = y_min + (j + 0.5) * sy`` with ``sx = (x_max - x_min) / NX``,
    ``sy = (y_max - y_min) / NY``. (SECOND used ``linspace`` including the range endpoints, which puts
    anchors up to half a cell off the feature cells, ``original_system.md`` §12.12; we use the centres.)
    Paper: range [0,-40,..,70.4,40,..], (NY, NX) = (200, 176) -> 0.4 m cells; size (w 1.6, l 3.9, h 1.56) m,
    z centre -1.0 m (1 m below the camera), rotations 0 and pi/2.
    """
    x0, y0, x1, y1 = float(point_cloud_range[0]), float(point_cloud_range[1]), float(point_cloud_range[3]), float(point_cloud_range[4])
    ny, nx = int(feature_shape[0]), int(feature_shape[1])
    sx, sy = (x1 - x0) / nx, (y1 - y0) / ny
    xs = x0 + (torch.arange(nx, device=device, dtype=dtype) + 0.5) * sx
    ys = y0 + (torch.arange(ny, device=device, dtype=dtype) + 0.5) * sy
    rot = torch.tensor([float(r) for r in rotations], device=device, dtype=dtype)
    r = rot.shape[0]
    out = torch.empty((r, ny, nx, 7), device=device, dtype=dtype)
    out[..., 0] = xs.view(1, 1, nx)
    out[..., 1] = ys.view(1, ny, 1)
    out[..., 2] = float(z_centre)
    out[..., 3:6] = torch.tensor([float(s) for s in size_lwh], device=device, dtype=dtype)
    out[..., 6] = rot.view(r, 1, 1)
    return out
