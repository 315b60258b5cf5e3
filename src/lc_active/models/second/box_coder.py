"""SECOND's ``ground_box3d_coder`` (``linear_dim: false``, ``encode_angle_vector: false``).

Boxes and anchors are ego ``(x, y, z, l, w, h, yaw)`` with geometric centres. With ``d = sqrt(l_a^2 + w_a^2)``
(the anchor's BEV diagonal):

    t = ((x - x_a) / d, (y - y_a) / d, (z - z_a) / h_a, log(l / l_a), log(w / w_a), log(h / h_a), yaw - yaw_a)
"""

from __future__ import annotations

import torch

__all__ = ["encode_boxes", "decode_boxes"]


def encode_boxes(boxes: torch.Tensor, anchors: torch.Tensor) -> torch.Tensor:
    """boxes (..., 7), anchors (..., 7) (broadcastable) -> residuals (..., 7). Sizes must be > 0."""
    xa, ya, za, la, wa, ha, ra = anchors.unbind(-1)
    xg, yg, zg, lg, wg, hg, rg = boxes.unbind(-1)
    d = torch.sqrt(la**2 + wa**2)
    return torch.stack(
        ((xg - xa) / d, (yg - ya) / d, (zg - za) / ha, torch.log(lg / la), torch.log(wg / wa), torch.log(hg / ha), rg - ra),
        dim=-1,
    )


def decode_boxes(codes: torch.Tensor, anchors: torch.Tensor) -> torch.Tensor:
    """Inverse of :func:`encode_boxes`: residuals (..., 7), anchors (..., 7) -> boxes (..., 7) (yaw not wrapped)."""
    xa, ya, za, la, wa, ha, ra = anchors.unbind(-1)
    xt, yt, zt, lt, wt, ht, rt = codes.unbind(-1)
    d = torch.sqrt(la**2 + wa**2)
    return torch.stack(
        (xt * d + xa, yt * d + ya, zt * ha + za, torch.exp(lt) * la, torch.exp(wt) * wa, torch.exp(ht) * ha, rt + ra),
        dim=-1,
    )
