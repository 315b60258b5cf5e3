"""Camera frame <-> ego frame, and KITTI camera boxes <-> ego boxes.

Camera frame: x right, y down, z forward (metres, origin at the camera centre).
Ego frame:    x forward, y left, z up, same origin (a pure axis permutation):
    x_ego =  z_cam,   y_ego = -x_cam,   z_ego = -y_cam.

Ego boxes are ``(x, y, z, l, w, h, yaw)`` with the geometric centre, ``l`` along the heading,
``yaw`` counter-clockwise about ego z from ego x. KITTI camera boxes are
``location (x, y, z)`` = bottom-face centre in the camera frame, ``dimensions (h, w, l)``
(the label-file order) and ``rotation_y`` about camera y (down). A car heading along ego +x
(camera +z) has ``rotation_y = -pi/2`` in KITTI's convention, so ``yaw = -rotation_y - pi/2``.
"""

from __future__ import annotations

import math

import torch

__all__ = [
    "cam_to_ego",
    "ego_to_cam",
    "kitti_to_ego_boxes",
    "ego_to_kitti_boxes",
    "wrap_angle",
]


def cam_to_ego(points: torch.Tensor) -> torch.Tensor:
    """Camera-frame points (..., 3+C) -> ego-frame points (..., 3+C); extra channels are kept."""
    x, y, z = points[..., 0], points[..., 1], points[..., 2]
    xyz = torch.stack((z, -x, -y), dim=-1)
    return torch.cat((xyz, points[..., 3:]), dim=-1)


def ego_to_cam(points: torch.Tensor) -> torch.Tensor:
    """Ego-frame points (..., 3+C) -> camera-frame points (..., 3+C); extra channels are kept."""
    x, y, z = points[..., 0], points[..., 1], points[..., 2]
    xyz = torch.stack((-y, -z, x), dim=-1)
    return torch.cat((xyz, points[..., 3:]), dim=-1)


def wrap_angle(angle: torch.Tensor) -> torch.Tensor:
    """Wrap radians into [-pi, pi)."""
    return torch.remainder(angle + math.pi, 2 * math.pi) - math.pi


def kitti_to_ego_boxes(location: torch.Tensor, dimensions_hwl: torch.Tensor, rotation_y: torch.Tensor) -> torch.Tensor:
    """KITTI camera boxes -> ego boxes.

    Args:
        location: (M, 3) bottom-face centre, camera frame, metres.
        dimensions_hwl: (M, 3) height, width, length in metres (KITTI label order).
        rotation_y: (M,) radians about camera y.
    Returns:
        (M, 7) ego boxes ``(x, y, z, l, w, h, yaw)``, geometric centre, yaw in [-pi, pi).
    """
    h, w, l = dimensions_hwl.unbind(-1)
    centre_cam = location.clone()
    centre_cam[..., 1] = location[..., 1] - h / 2  # camera y points down: the centre is h/2 above the bottom
    centre = cam_to_ego(centre_cam)
    yaw = wrap_angle(-rotation_y - math.pi / 2)
    return torch.cat((centre, torch.stack((l, w, h, yaw), dim=-1)), dim=-1)


def ego_to_kitti_boxes(boxes: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Ego boxes (M, 7) -> (location (M, 3) bottom centre in camera frame, dimensions_hwl (M, 3), rotation_y (M,))."""
    centre_cam = ego_to_cam(boxes[..., :3])
    l, w, h, yaw = boxes[..., 3], boxes[..., 4], boxes[..., 5], boxes[..., 6]
    location = centre_cam.clone()
    location[..., 1] = centre_cam[..., 1] + h / 2
    rotation_y = wrap_angle(-yaw - math.pi / 2)
    return location, torch.stack((h, w, l), dim=-1), rotation_y
