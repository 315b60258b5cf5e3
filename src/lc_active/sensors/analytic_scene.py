"""A procedurally built analytic test scene for demos and benchmarks: ground plane, box fronts, a far wall.

This is not the dataset generator (``lc_active.data.synthetic``); it is a closed-form depth map whose
geometry tests and benchmarks can reason about.
"""

from __future__ import annotations

import torch

from lc_active.geometry.camera import PinholeCamera

__all__ = ["box_street_depth"]


def box_street_depth(
    camera: PinholeCamera,
    boxes_xzwh: list[tuple[float, float, float, float]] = ((-4.0, 12.0, 1.8, 1.5), (3.5, 20.0, 1.8, 1.5), (-2.0, 32.0, 4.0, 2.5)),
    camera_height_m: float = 1.65,
    wall_depth_m: float = 60.0,
    dtype=torch.float64,
) -> torch.Tensor:
    """Depth map (H, W) in metres of a flat street seen from ``camera_height_m``.

    Args:
        camera: the camera.
        boxes_xzwh: fronto-parallel box faces standing on the ground: (centre x, depth z, width, height), m.
        camera_height_m: camera height above the ground (m); the ground is the plane y = camera_height_m.
        wall_depth_m: a fronto-parallel wall closing the street (m).
    Returns:
        (H, W) planar depth, the nearest of ground, boxes and wall per pixel.
    """
    rays = camera.pixel_rays(dtype=dtype)  # z = 1
    inf = torch.tensor(float("inf"), dtype=dtype)
    ground = torch.where(rays[..., 1] > 0, camera_height_m / rays[..., 1], inf)
    depth = torch.minimum(ground, torch.full_like(ground, wall_depth_m))
    for x, z, w, h in boxes_xzwh:
        px, py = rays[..., 0] * z, rays[..., 1] * z
        face = ((px - x).abs() <= w / 2) & (py <= camera_height_m) & (py >= camera_height_m - h)
        depth = torch.where(face & (depth > z), torch.full_like(depth, z), depth)
    return depth
