"""Entropy map from detector scores, and its camera-xz grid for the planner."""

import math

import pytest
import torch

from lc_active.geometry.frames import ego_to_cam
from lc_active.models.second import make_anchors
from lc_active.uncertainty import anchor_map_to_camera_grid, binary_entropy_bits, entropy_map, probability_map, uncertainty_map


def test_binary_entropy_values():
    p = torch.tensor([0.0, 1.0, 0.5, 0.25, 0.75])
    h = binary_entropy_bits(p)
    ref = -(0.25 * math.log2(0.25) + 0.75 * math.log2(0.75))
    assert h[0] == 0.0 and h[1] == 0.0 and abs(float(h[2]) - 1.0) < 1e-7
    assert abs(float(h[3]) - ref) < 1e-6 and abs(float(h[4]) - ref) < 1e-6
    # the paper's clip gives ~1.8e-4 bits at 0 and 1
    hc = binary_entropy_bits(torch.tensor([0.0, 1.0]), clip=1e-5)
    assert torch.all((hc > 0) & (hc < 2e-4))
    assert torch.isnan(binary_entropy_bits(torch.tensor([float("nan")]))).all()


def test_entropy_map_from_logits_mean_and_max():
    logits = torch.zeros(1, 2, 3, 4)            # p = 0.5 everywhere -> 1 bit
    logits[0, 0, 0, 0] = 200.0                  # p = 1 -> 0 bits
    logits[0, 1, 0, 0] = -200.0                 # p = 0 -> 0 bits
    logits[0, 1, 1, 1] = 200.0                  # one rotation certain, the other p = 0.5
    m = entropy_map(logits, "mean")
    assert m.shape == (1, 3, 4)
    assert m[0, 0, 0] == 0.0 and abs(float(m[0, 1, 1]) - 0.5) < 1e-7 and abs(float(m[0, 2, 3]) - 1.0) < 1e-7
    mx = entropy_map(logits, "max")
    assert mx[0, 0, 0] == 0.0 and abs(float(mx[0, 1, 1]) - 1.0) < 1e-7
    assert not entropy_map(logits.requires_grad_()).requires_grad
    with pytest.raises(ValueError):
        entropy_map(logits.detach(), "sum")
    with pytest.raises(ValueError):
        entropy_map(torch.zeros(2, 3, 4))


def test_probability_map_from_logits_mean_and_max():
    logits = torch.zeros(1, 2, 2, 3)  # p = 0.5
    logits[0, 0, 1, 2] = math.log(3.0)  # p = 0.75 on one rotation, 0.5 on the other
    logits[0, 1, 0, 0] = -200.0  # p = 0
    m = probability_map(logits, "mean")
    assert m.shape == (1, 2, 3)
    assert float(m[0, 1, 2]) == pytest.approx(0.625, abs=1e-6) and float(m[0, 0, 0]) == pytest.approx(0.25, abs=1e-6)
    assert float(m[0, 0, 1]) == pytest.approx(0.5, abs=1e-7)
    mx = probability_map(logits, "max")
    assert float(mx[0, 1, 2]) == pytest.approx(0.75, abs=1e-6) and float(mx[0, 0, 0]) == pytest.approx(0.5, abs=1e-7)
    assert not probability_map(logits.requires_grad_()).requires_grad
    with pytest.raises(ValueError, match="reduce"):
        probability_map(logits.detach(), "sum")


def test_camera_grid_maps_each_cell_to_its_metric_position():
    rng = [0.0, -40.0, -3.0, 70.4, 40.0, 1.0]
    anchors = make_anchors(rng, (200, 176))
    vals = torch.rand(2, 200, 176)
    cam, grid = anchor_map_to_camera_grid(vals, anchors)
    assert cam.shape == (2, grid.nx, grid.nz) == (2, 200, 176)
    assert abs(grid.dx - 0.4) < 1e-5 and abs(grid.dz - 0.4) < 1e-5
    assert abs(grid.x0 + 39.8) < 1e-4 and abs(grid.z0 - 0.2) < 1e-5
    gx, gz = grid.centres()
    # every camera cell holds the value of the ego anchor cell at the same metric point
    for a, c in [(0, 0), (17, 33), (199, 175), (120, 5)]:
        j = 199 - a
        ego_centre = anchors[0, j, c, :3]
        cam_pt = ego_to_cam(ego_centre)
        assert abs(float(cam_pt[0] - gx[a])) < 1e-4 and abs(float(cam_pt[2] - gz[c])) < 1e-4
        assert cam[1, a, c] == vals[1, j, c]


def test_uncertainty_map_pipeline_and_shape_mismatch():
    anchors = make_anchors([0, -20, -3, 40, 20, 1], (100, 100))
    logits = torch.zeros(3, 2, 100, 100)
    ent, grid = uncertainty_map(logits, anchors)
    assert ent.shape == (3, 100, 100) and torch.allclose(ent, torch.ones_like(ent))
    assert grid.extent() == pytest.approx((-20.0, 20.0, 0.0, 40.0), abs=1e-4)
    with pytest.raises(ValueError):
        anchor_map_to_camera_grid(torch.zeros(1, 50, 100), anchors)
