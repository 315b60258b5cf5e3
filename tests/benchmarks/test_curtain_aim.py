"""benchmarks/curtain_aim.py: the footprint test and the visible surface against hand-worked geometry."""

import math
import sys
from pathlib import Path

import torch

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "benchmarks"))
import curtain_aim as A  # noqa: E402

from lc_active.geometry.camera import PinholeCamera  # noqa: E402
from lc_active.sensors.analytic_scene import box_street_depth  # noqa: E402
from lc_active.sensors.curtain import CurtainSimulator  # noqa: E402
from lc_active.sensors.device import LightCurtainDevice  # noqa: E402


def test_footprint_of_a_rotated_box_by_hand():
    # a 4 x 2 m box at ego (10, 5) turned by 90 degrees: 2 m along x, 4 m along y
    box = torch.tensor([[10.0, 5.0, 0.0, 4.0, 2.0, 1.5, math.pi / 2]], dtype=torch.float64)
    xy = torch.tensor([[10.0, 5.0], [10.9, 6.9], [11.1, 5.0], [10.0, 7.1], [float("nan"), float("nan")]], dtype=torch.float64)
    assert A.in_footprint(xy, box)[:, 0].tolist() == [True, True, False, False, False]


def test_the_visible_surface_of_fronto_parallel_faces_is_their_depth():
    """On the analytic street every column between a face's edges (x / z = (u - cx) / fx) sees the box at the face's
    depth, and no column whose ray misses the box's footprint sees it."""
    device = LightCurtainDevice(PinholeCamera.from_hfov(1242, 375, 81.16352842604304)).scaled(0.25)
    camera, height, length = device.camera, 1.65, 4.0
    faces = ((-4.0, 12.0, 1.8, 1.5), (3.5, 20.0, 1.8, 1.5))
    depth = box_street_depth(camera, faces, height, wall_depth_m=60.0).float()
    boxes = torch.tensor([[z + length / 2, -x, -(height - h / 2), length, w, h, 0.0] for x, z, w, h in faces], dtype=torch.float64)
    surface = A.visible_surface_depth(depth, camera, CurtainSimulator(device, 50 / 255, 2.0), boxes)
    u = torch.arange(camera.width, dtype=torch.float64) + 0.5
    for m, (x, z, w, _) in enumerate(faces):
        slope = (u - camera.cx) / camera.fx
        inside = (slope > (x - w / 2 + 0.05) / z) & (slope < (x + w / 2 - 0.05) / z)  # a pixel clear of the edges
        assert bool(inside.any())
        assert torch.allclose(surface[inside, m], torch.full((int(inside.sum()),), z, dtype=torch.float64), atol=1e-4)
        # a column whose ray misses the box's footprint (grown by the 0.1 m margin) shows none of it
        corners = [(x + sx * (w / 2 + 0.1)) / (z + dz) for sx in (-1, 1) for dz in (-0.1, length + 0.1)]
        outside = (slope < min(corners)) | (slope > max(corners))
        assert bool(outside.any()) and bool(torch.isinf(surface[outside, m]).all())
