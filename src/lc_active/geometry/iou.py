"""Exact rotated-box overlaps: bird's-eye-view (BEV) IoU and 3D IoU of ego-frame boxes, batched in torch.

Boxes are ego-frame ``(x, y, z, l, w, h, yaw)`` (metres, radians; geometric centre; ``l`` along the
heading, ``yaw`` counter-clockwise about ego z from ego x; see :mod:`lc_active.geometry.frames`).

* BEV IoU: area of the intersection of the two rotated rectangles in the ego xy-plane over the area of
  their union.
* 3D IoU: BEV intersection area x overlap of the vertical extents ``[z - h/2, z + h/2]`` over the union
  of the two volumes (the KITTI ``box3d_overlap`` definition; boxes only rotate about the vertical).

Algorithm: box ``a``'s rectangle is expressed in the frame of box ``b`` (where ``b`` is axis-aligned and
centred), clipped by ``b``'s four edge half-planes (Sutherland-Hodgman, vectorised over all pairs, no
Python loop over boxes), and measured with the shoelace formula. Every intermediate polygon is convex,
so clipping a k-gon by one half-plane gives at most k + 1 vertices and the result has at most
4 + 4 = 8; buffers are fixed at 8 vertices.

Precision: computed in float64 in coordinates relative to box ``b``'s centre (no cancellation from
positions ~70 m away from the origin); results are returned in the inputs' floating dtype. A vertex within
``EPS_M`` = 1e-12 m of a clipping line counts as inside, which makes shared edges and identical boxes
exact (area error at most ``EPS_M`` x perimeter). All areas come from the same shoelace sum and the
intersection is clamped to ``[0, min(area_a, area_b)]``, so identical boxes give exactly 1.

Conventions for degenerate input (documented behaviour, tested): boxes with zero length, width (or, for
3D IoU, height) have zero area (volume) and an IoU of 0 with every box, themselves included; negative
sizes, non-finite values, non-float dtypes and wrong shapes raise ``ValueError`` (non-tensors ``TypeError``).

Works on any device (CPU or CUDA) unchanged; pairs are processed in chunks of ``CHUNK_PAIRS`` to bound
memory, and pairs whose circumscribed circles do not meet are skipped (their IoU is 0), so the
(N, M) functions cost about N x M x 100 B beyond the output plus work proportional to the overlapping pairs.
"""

from __future__ import annotations

import torch

__all__ = [
    "EPS_M",
    "box_corners_bev",
    "bev_iou",
    "iou_3d",
    "bev_iou_aligned",
    "iou_3d_aligned",
    "bev_and_3d_iou_aligned",
]

EPS_M = 1e-12
"""Tolerance (metres) of the inside test of polygon clipping."""

CHUNK_PAIRS = 1 << 17
"""Pairs clipped per chunk: 131072 pairs x 8 vertices x 2 coords x 8 B = 16 MiB per buffer."""

_MAX_VERTS = 8


def _check_boxes(boxes: torch.Tensor, name: str) -> None:
    if not isinstance(boxes, torch.Tensor):
        raise TypeError(f"{name} must be a torch.Tensor of ego boxes (N, 7), got {type(boxes).__name__}")
    if boxes.dim() != 2 or boxes.shape[1] != 7:
        raise ValueError(
            f"{name} must have shape (N, 7) = (x, y, z, l, w, h, yaw) ego boxes, got {tuple(boxes.shape)}; "
            "convert KITTI camera boxes with lc_active.geometry.frames.kitti_to_ego_boxes"
        )
    if not boxes.is_floating_point():
        raise ValueError(f"{name} must be a floating-point tensor, got dtype {boxes.dtype}")
    if boxes.numel() == 0:
        return
    if not bool(torch.isfinite(boxes).all()):
        bad = (~torch.isfinite(boxes)).any(dim=1).nonzero().flatten()[:5].tolist()
        raise ValueError(f"{name} contains NaN or infinite values (rows {bad}...); drop or fix those boxes first")
    if bool((boxes[:, 3:6] < 0).any()):
        bad = (boxes[:, 3:6] < 0).any(dim=1).nonzero().flatten()[:5].tolist()
        raise ValueError(f"{name} has negative sizes l, w or h (rows {bad}...); sizes must be >= 0")


def _out_dtype(a: torch.Tensor, b: torch.Tensor) -> torch.dtype:
    return torch.promote_types(a.dtype, b.dtype)


def box_corners_bev(boxes: torch.Tensor) -> torch.Tensor:
    """BEV corners (N, 4, 2) of ego boxes (N, >=7), counter-clockwise, ego xy in metres.

    Order: front-left, rear-left, rear-right, front-right (front = +l/2 along the heading).
    """
    x, y, l, w, yaw = boxes[:, 0], boxes[:, 1], boxes[:, 3], boxes[:, 4], boxes[:, 6]
    sx = torch.tensor([0.5, -0.5, -0.5, 0.5], dtype=boxes.dtype, device=boxes.device)
    sy = torch.tensor([0.5, 0.5, -0.5, -0.5], dtype=boxes.dtype, device=boxes.device)
    lx, ly = l[:, None] * sx, w[:, None] * sy  # (N, 4) local corners
    c, s = torch.cos(yaw)[:, None], torch.sin(yaw)[:, None]
    return torch.stack((x[:, None] + c * lx - s * ly, y[:, None] + s * lx + c * ly), dim=-1)


def _clip_axis(poly: torch.Tensor, n: torch.Tensor, axis: int, sign: float, half: torch.Tensor):
    """Clip convex polygons by the half-plane ``sign * v[axis] <= half`` (an edge of an axis-aligned box).

    Args:
        poly: (P, K, 2) vertices; the first ``n[p]`` of row p are valid, in counter-clockwise order.
        n: (P,) vertex counts.
        axis: 0 (x) or 1 (y); sign: +1.0 or -1.0; half: (P,) the half-size along ``axis``.
    Returns:
        (P, min(2K, 8), 2) clipped vertices (valid ones first, same orientation) and their counts (P,).
    """
    P, K, _ = poly.shape
    idx = torch.arange(K, device=poly.device)
    valid = idx < n[:, None]
    nxt = torch.where(idx + 1 < n[:, None], idx + 1, 0)  # cyclic successor among the valid vertices
    d = half[:, None] - sign * poly[..., axis]  # distance inside the edge, metres
    d_next = torch.gather(d, 1, nxt)
    inside, inside_next = d >= -EPS_M, d_next >= -EPS_M
    keep = valid & inside
    crosses = valid & (inside != inside_next)
    # |d - d_next| > EPS_M where the two ends are on different sides, so the division is safe there
    t = (d / torch.where(crosses, d - d_next, torch.ones_like(d))).clamp(0.0, 1.0)
    poly_next = torch.gather(poly, 1, nxt[..., None].expand(P, K, 2))
    hit = torch.addcmul(poly, t[..., None], poly_next - poly)
    hit[..., axis] = (sign * half)[:, None].expand(P, K)  # the crossing lies on the edge exactly
    # compaction: vertex i (if kept) and then its crossing (if any) go to consecutive output slots
    count = keep.long() + crosses.long()
    first = count.cumsum(dim=1) - count
    cap = min(2 * K, _MAX_VERTS)
    dump = torch.full_like(first, cap)  # slot `cap` collects the unused entries
    out = poly.new_zeros(P, cap + 1, 2)
    out.scatter_(1, torch.where(keep & (first < cap), first, dump)[..., None].expand(P, K, 2), poly)
    second = first + keep.long()
    out.scatter_(1, torch.where(crosses & (second < cap), second, dump)[..., None].expand(P, K, 2), hit)
    return out[:, :cap], count.sum(dim=1).clamp(max=cap)


def _polygon_area(poly: torch.Tensor, n: torch.Tensor) -> torch.Tensor:
    """Shoelace area (P,) of counter-clockwise polygons (P, K, 2) with n (P,) valid vertices."""
    P, K, _ = poly.shape
    idx = torch.arange(K, device=poly.device)
    valid = idx < n[:, None]
    nxt = torch.where(idx + 1 < n[:, None], idx + 1, 0)
    poly_next = torch.gather(poly, 1, nxt[..., None].expand(P, K, 2))
    cross = poly[..., 0] * poly_next[..., 1] - poly[..., 1] * poly_next[..., 0]
    return (0.5 * torch.where(valid, cross, torch.zeros_like(cross)).sum(dim=1)).clamp(min=0.0)


def _near(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """Whether the circumscribed BEV circles (radius sqrt(l^2 + w^2) / 2) of a[i] and b[i] meet and
    both boxes have positive area; broadcasts like its arguments (..., 7)."""
    r = 0.5 * (torch.hypot(a[..., 3], a[..., 4]) + torch.hypot(b[..., 3], b[..., 4]))
    dist = torch.hypot(a[..., 0] - b[..., 0], a[..., 1] - b[..., 1])
    return (dist <= r + EPS_M) & (a[..., 3] * a[..., 4] > 0) & (b[..., 3] * b[..., 4] > 0)


def _pair_overlaps(a: torch.Tensor, b: torch.Tensor, ia: torch.Tensor, ib: torch.Tensor):
    """(BEV IoU, 3D IoU), each (P,) float64, of the pairs (a[ia[p]], b[ib[p]]) of validated boxes."""
    P = ia.numel()
    bev, iou3 = a.new_zeros(P, dtype=torch.float64), a.new_zeros(P, dtype=torch.float64)
    for start in range(0, P, CHUNK_PAIRS):
        sl = slice(start, start + CHUNK_PAIRS)
        aa, bb = a[ia[sl]].double(), b[ib[sl]].double()
        # a in the frame of b (centre at the origin, axes along b's length and width): b becomes the
        # axis-aligned rectangle |x| <= l_b / 2, |y| <= w_b / 2, and positions far away lose no precision
        dx, dy = aa[:, 0] - bb[:, 0], aa[:, 1] - bb[:, 1]
        c, s = torch.cos(bb[:, 6]), torch.sin(bb[:, 6])
        local = torch.stack((c * dx + s * dy, c * dy - s * dx, aa[:, 2], aa[:, 3], aa[:, 4], aa[:, 5],
                             aa[:, 6] - bb[:, 6]), dim=1)
        poly = corners_a = box_corners_bev(local)
        n = four = torch.full((poly.shape[0],), 4, device=a.device, dtype=torch.long)
        half_l, half_w = bb[:, 3] / 2, bb[:, 4] / 2
        for axis, sign, half in ((0, 1.0, half_l), (1, 1.0, half_w), (0, -1.0, half_l), (1, -1.0, half_w)):
            poly, n = _clip_axis(poly, n, axis, sign, half)
        inter = _polygon_area(poly, n)
        local_b = torch.zeros_like(bb)
        local_b[:, 3:5] = bb[:, 3:5]
        clip = box_corners_bev(local_b)
        # Areas by the same shoelace sum as the intersection: identical boxes then give exactly 1.
        area_a, area_b = _polygon_area(corners_a, four), _polygon_area(clip, four)
        inter = torch.minimum(inter, torch.minimum(area_a, area_b))
        bev[sl] = _safe_ratio(inter, area_a + area_b - inter)

        top_a, bottom_a = aa[:, 2] + aa[:, 5] / 2, aa[:, 2] - aa[:, 5] / 2
        top_b, bottom_b = bb[:, 2] + bb[:, 5] / 2, bb[:, 2] - bb[:, 5] / 2
        dz = torch.minimum(top_a, top_b) - torch.maximum(bottom_a, bottom_b)
        # heights as top - bottom (not h) so that identical boxes give dz == height bit for bit
        vol_a, vol_b = area_a * (top_a - bottom_a), area_b * (top_b - bottom_b)
        inter_v = torch.minimum(inter * dz.clamp(min=0.0), torch.minimum(vol_a, vol_b))
        iou3[sl] = _safe_ratio(inter_v, vol_a + vol_b - inter_v)
    return bev, iou3


def _safe_ratio(inter: torch.Tensor, union: torch.Tensor) -> torch.Tensor:
    """inter / union clamped to [0, 1], 0 where the union is 0 (two empty boxes)."""
    positive = union > 0
    ratio = inter / torch.where(positive, union, torch.ones_like(union))
    return torch.where(positive, ratio, torch.zeros_like(ratio)).clamp(0.0, 1.0)


def _check_aligned(a: torch.Tensor, b: torch.Tensor) -> None:
    _check_boxes(a, "a")
    _check_boxes(b, "b")
    if a.shape[0] != b.shape[0]:
        raise ValueError(
            f"aligned IoU needs the same number of boxes in a and b, got {a.shape[0]} and {b.shape[0]}; "
            "use bev_iou / iou_3d for all N x M pairs"
        )
    if a.device != b.device:
        raise ValueError(f"a is on {a.device} but b on {b.device}; move both to one device")


def bev_and_3d_iou_aligned(a: torch.Tensor, b: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """BEV IoU and 3D IoU of the pairs (a[i], b[i]), computing each intersection polygon once.

    Args:
        a, b: (P, 7) ego boxes ``(x, y, z, l, w, h, yaw)``, metres and radians, same device.
    Returns:
        ``(bev, iou3d)``, each (P,) in [0, 1], dtype promoted from the inputs, on their device.
    """
    _check_aligned(a, b)
    dtype = _out_dtype(a, b)
    bev, iou3 = a.new_zeros(a.shape[0], dtype=dtype), a.new_zeros(a.shape[0], dtype=dtype)
    sel = _near(a, b).nonzero().flatten()
    if sel.numel():
        bev_sel, iou3_sel = _pair_overlaps(a, b, sel, sel)
        bev[sel], iou3[sel] = bev_sel.to(dtype), iou3_sel.to(dtype)
    return bev, iou3


def bev_iou_aligned(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """BEV IoU (P,) of the pairs (a[i], b[i]) of ego boxes a, b (P, 7); see the module docstring."""
    return bev_and_3d_iou_aligned(a, b)[0]


def iou_3d_aligned(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """3D IoU (P,) of the pairs (a[i], b[i]) of ego boxes a, b (P, 7); see the module docstring."""
    return bev_and_3d_iou_aligned(a, b)[1]


def _all_pairs(a: torch.Tensor, b: torch.Tensor, which: int) -> torch.Tensor:
    _check_boxes(a, "a")
    _check_boxes(b, "b")
    if a.device != b.device:
        raise ValueError(f"a is on {a.device} but b on {b.device}; move both to one device")
    out = a.new_zeros(a.shape[0], b.shape[0], dtype=_out_dtype(a, b))
    ia, ib = _near(a[:, None, :], b[None, :, :]).nonzero(as_tuple=True)
    if ia.numel():
        out[ia, ib] = _pair_overlaps(a, b, ia, ib)[which].to(out.dtype)
    return out


def bev_iou(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """BEV IoU of every pair of ego boxes.

    Args:
        a: (N, 7) ego boxes ``(x, y, z, l, w, h, yaw)``, metres and radians (z and h are ignored).
        b: (M, 7) ego boxes, same device.
    Returns:
        (N, M) IoU in [0, 1] of the rotated rectangles in the ego xy-plane; dtype promoted from the
        inputs, on their device. Zero-area boxes have IoU 0 with everything.
    """
    return _all_pairs(a, b, 0)


def iou_3d(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """3D IoU of every pair of ego boxes.

    Args:
        a: (N, 7) ego boxes ``(x, y, z, l, w, h, yaw)``, metres and radians.
        b: (M, 7) ego boxes, same device.
    Returns:
        (N, M) IoU in [0, 1]: BEV intersection area x vertical overlap over the union of the volumes;
        dtype promoted from the inputs, on their device. Zero-volume boxes have IoU 0 with everything.
    """
    return _all_pairs(a, b, 1)
