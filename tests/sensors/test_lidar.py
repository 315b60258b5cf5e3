import math

import pytest
import torch

from lc_active.geometry.camera import PinholeCamera
from lc_active.sensors.lidar import multi_beam_lidar, single_beam_lidar

CAMERA = PinholeCamera.from_hfov(1242, 375, 81.16352842604304)


def test_single_beam_on_a_wall_gives_one_return_per_0p4_degrees():
    depth = torch.full((1, CAMERA.height, CAMERA.width), 10.0)
    pts = single_beam_lidar()(depth, CAMERA)
    assert pts.shape[0] == math.floor(math.degrees(CAMERA.hfov) / 0.4)  # 202 sectors over 81.16 deg
    az = torch.atan2(pts[:, 1], pts[:, 3]).double()
    assert torch.allclose(az.diff(), torch.full_like(az.diff(), math.radians(0.4)), atol=1e-6)
    assert torch.allclose(pts[:, 2], torch.full_like(pts[:, 2], 0.3))  # 0.3 m below the camera
    assert torch.allclose(pts[:, 3], torch.full_like(pts[:, 3], 10.0))
    assert (pts[:, 4] == 1).all()


def test_single_beam_sees_first_surface_not_a_band():
    # ground 1.65 m below the camera never meets a horizontal beam 0.3 m below it; a low kerb
    # (top 1.4 m below the camera) in front of a wall does not block the beam either
    rows = torch.arange(CAMERA.height, dtype=torch.float64) + 0.5 - CAMERA.cy
    ground = torch.where(rows > 0, 1.65 * CAMERA.fy / rows, torch.tensor(math.inf, dtype=torch.float64))
    depth = ground.view(1, -1, 1).expand(1, -1, CAMERA.width).clone()
    assert single_beam_lidar()(depth, CAMERA).shape[0] == 0
    depth[0, : int(CAMERA.cy) + 20] = torch.minimum(depth[0, : int(CAMERA.cy) + 20], torch.tensor(25.0, dtype=torch.float64))
    pts = single_beam_lidar()(depth, CAMERA)
    assert pts.shape[0] > 0 and torch.allclose(pts[:, 3], torch.full_like(pts[:, 3], 25.0))


def test_single_beam_respects_range_limit_and_empty_scene():
    far = torch.full((1, CAMERA.height, CAMERA.width), 90.0)
    assert single_beam_lidar()(far, CAMERA).shape[0] == 0
    sky = torch.full((2, CAMERA.height, CAMERA.width), math.inf)
    assert single_beam_lidar()(sky, CAMERA).shape == (0, 5)


def test_multi_beam_elevations_and_counts():
    lidar = multi_beam_lidar(64)
    assert lidar.elevations_deg[0] == pytest.approx(-13.45) and lidar.elevations_deg[-1] == pytest.approx(13.45)
    depth = torch.full((1, CAMERA.height, CAMERA.width), 20.0)
    pts = multi_beam_lidar(2)(depth, CAMERA)
    n_az = math.floor(math.degrees(CAMERA.hfov) / 0.08)
    assert pts.shape[0] == 2 * n_az
    elev = torch.atan2(-pts[:, 2], torch.hypot(pts[:, 1], pts[:, 3]))
    assert torch.allclose(elev.abs().double(), torch.full_like(elev.double(), math.radians(26.9 * 2 / 64 / 2)), atol=1e-5)


def test_batch_index_column():
    depth = torch.stack((torch.full((CAMERA.height, CAMERA.width), 10.0), torch.full((CAMERA.height, CAMERA.width), math.inf)))
    pts = single_beam_lidar()(depth, CAMERA)
    assert set(pts[:, 0].tolist()) == {0.0}
