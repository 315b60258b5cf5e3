"""Observed cells, the beam's slab, and the visibility-aware utility, against hand-worked grids and geometry."""

import math

import pytest
import torch

from lc_active.geometry.bev import BevGrid
from lc_active.uncertainty import binary_entropy_bits
from lc_active.visibility import load_prior_map, observed_cells, sensed_by_curtains, unobserved_share, visibility_utility

GRID = BevGrid(x0=-4.0, z0=0.0, dx=1.0, dz=1.0, nx=9, nz=12)  # cells centred at x = -4..4, z = 0..11


def test_lidar_ray_observes_the_cells_up_to_its_return_and_nothing_behind():
    # one return straight ahead at z = 6 (ego x = 6, y = 0), one at camera x = +3, z = 4 (ego y = -3)
    pts = torch.tensor([[0, 6.0, 0.0, 0.0, 1.0], [1, 4.0, -3.0, 0.0, 1.0]])
    seen = observed_cells(pts, 2, GRID)
    centre = 4  # cell index of camera x = 0
    assert seen[0, centre, : 6 + 1].all() and not seen[0, centre, 7:].any()  # up to and including the return
    assert int(seen[0].sum()) == 7  # nothing off the ray
    # sample 1: the ray from (0, 0) to (3, 4). Cells whose centre lies within a quarter cell of the segment are
    # certainly crossed; cells whose centre is farther than a cell's half-diagonal + a quarter are certainly not
    x, z = GRID.centres()
    cx, cz = torch.meshgrid(x, z, indexing="ij")
    s_par = ((cx * 3 + cz * 4) / 25).clamp(0, 1)  # projection onto the segment, as a fraction of it
    dist = torch.sqrt((cx - 3 * s_par) ** 2 + (cz - 4 * s_par) ** 2)
    assert seen[1][dist <= 0.25].all()
    assert not seen[1][dist > math.sqrt(0.5) + 0.25].any()
    assert not seen[1, :, 5:].any()


def test_curtain_points_observe_only_their_own_cells():
    pts = torch.zeros(0, 5)
    profile = torch.full((1, 5, 2), float("nan"))
    profile[0, 1] = torch.tensor([-2.0, 9.0])
    profile[0, 3] = torch.tensor([2.2, 8.9])
    seen = observed_cells(pts, 1, GRID, [profile])
    assert {tuple(c) for c in seen[0].nonzero().tolist()} == {(2, 9), (6, 9)}
    assert torch.equal(sensed_by_curtains(1, GRID, [profile]), seen)  # what curtain_memory zeroes for the next curtain


def test_visibility_utility_keeps_entropy_and_floors_unobserved_cells_at_the_prior_entropy():
    p0 = 0.01
    h0 = -(p0 * math.log2(p0) + (1 - p0) * math.log2(1 - p0))
    entropy = torch.tensor([[[0.0, 0.5], [0.001, 0.9]]])
    observed = torch.tensor([[[True, False], [False, True]]])
    out = visibility_utility(entropy, ~observed, p0)
    assert out.flatten().tolist() == pytest.approx([0.0, 0.5, h0, 0.9])
    # a cell a quarter unobserved keeps the entropy of the prior's quarter, p0 / 4
    share = torch.tensor([[[0.0, 0.25], [0.25, 1.0]]])
    h4 = -(p0 / 4 * math.log2(p0 / 4) + (1 - p0 / 4) * math.log2(1 - p0 / 4))
    assert visibility_utility(entropy, share, p0).flatten().tolist() == pytest.approx([0.0, 0.5, h4, 0.9])
    assert float(binary_entropy_bits(torch.tensor(p0))) == pytest.approx(h0)
    with pytest.raises(ValueError, match="prior_occupancy"):
        visibility_utility(entropy, observed, 0.0)


def test_a_pitched_beam_leaves_the_cars_under_it_unobserved_by_their_height():
    """A body pitched nose up by theta over flat ground: its horizontal beam, 0.3 m below a camera 1.65 m up, is
    h(x) = 1.35 cos(theta) + x sin(theta) above the road at ego x metres ahead. A car in a cell the beam crosses at
    height h was seen unless it is lower than h: the unobserved share is P(height < h) for U(1.5, 2.0) heights,
    so between its values at the cell's near and far edge; the return's cell is observed, cells behind it not."""
    theta = math.atan(0.05)
    ground = torch.tensor([[math.sin(theta), 0.0, math.cos(theta), 1.65 * math.cos(theta)]], dtype=torch.float64)
    origin = (0.0, 0.0, -0.3)
    far = 10.0
    end = torch.tensor([[0, far, 0.0, -0.3, 1.0]], dtype=torch.float64)  # a return straight ahead, on the beam
    lo, hi = 1.5, 2.0
    share = unobserved_share(end, 1, GRID, ground=ground, object_height_m=(lo, hi), lidar_origin=origin)[0, 4]

    def expected(x):
        h = (x * math.sin(theta) + 1.35 * math.cos(theta))
        return min(max((h - lo) / (hi - lo), 0.0), 1.0)

    for j in range(int(far)):
        assert expected(max(j - 0.5, 0.0)) - 1e-6 <= float(share[j]) <= expected(j + 0.5) + 1e-6, j
    assert float(share[3]) == 0.0 and float(share[9]) > 0.5  # h = 1.35 + 0.15 at 3 m: every car is taller
    assert float(share[int(far)]) == 0.0 and (share[int(far) + 1 :] == 1.0).all()
    # a level body: the same beam stays at 1.35 m and observes every cell it crosses, as the column model
    level = torch.tensor([[0.0, 0.0, 1.0, 1.65]], dtype=torch.float64)
    flat = unobserved_share(end, 1, GRID, ground=level, object_height_m=(lo, hi), lidar_origin=origin)
    assert torch.equal(flat == 0, observed_cells(end, 1, GRID))
    with pytest.raises(ValueError, match="object_height_m"):
        unobserved_share(end, 1, GRID, ground=level, object_height_m=(2.0, 1.5))
    # with occlusion the cells behind the return, on its ray, have nothing left to gain; the rest is unchanged
    occluded = unobserved_share(end, 1, GRID, ground=ground, object_height_m=(lo, hi), lidar_origin=origin, occlusion=True)
    assert (occluded[0, 4, int(far):] == 0).all()
    assert torch.equal(occluded[0, 4, : int(far)], share[: int(far)])
    assert (occluded[0, [0, 1, 2, 3, 5, 6, 7, 8]] == 1).all()


def test_the_slab_model_needs_ground_planes():
    from lc_active.active import ActivePerception

    loop = ActivePerception(None, None, None, utility="visibility", prior_occupancy=0.01, beam_visibility="slab")
    with pytest.raises(ValueError, match="ground planes"):
        loop._slab(None, torch.zeros(1, 2, 2))
    with pytest.raises(ValueError, match="beam_visibility"):
        ActivePerception(None, None, None, beam_visibility="cone")


def test_unknown_return_feature_is_rejected():
    """The ablation switch takes "intensity" (the paper) or "one" (returns fused with the LiDAR feature 1.0)."""
    from lc_active.active import ActivePerception

    with pytest.raises(ValueError, match="return_feature"):
        ActivePerception(None, None, None, return_feature="colour")


def test_a_prior_map_floors_each_cell_at_its_own_prior_entropy(tmp_path):
    entropy = torch.tensor([[[0.5, 0.0, 0.0]]])  # (B=1, nx=1, nz=3) bits
    unobserved = torch.tensor([[[1.0, 1.0, 0.5]]])
    prior = torch.tensor([[0.5, 0.1, 0.1]])  # (nx, nz)
    # H(0.5) = 1 > 0.5; H(0.1) = 0.469; the half-unobserved cell: H(0.05) = 0.286 (hand-worked from -p lg p - q lg q)
    expected = torch.tensor([[[1.0, 0.4690, 0.2864]]])
    torch.testing.assert_close(visibility_utility(entropy, unobserved, prior), expected, atol=1e-4, rtol=0)
    with pytest.raises(ValueError, match="measure it again"):
        visibility_utility(entropy, unobserved, torch.zeros(2, 3))
    torch.save({"prior": prior}, tmp_path / "map.pt")
    assert torch.equal(load_prior_map(tmp_path / "map.pt"), prior)
    with pytest.raises(FileNotFoundError, match="prior_occupancy.py --map"):
        load_prior_map(tmp_path / "missing.pt")
    torch.save({"prior": torch.tensor([[0.5, 1.5]])}, tmp_path / "bad.pt")
    with pytest.raises(ValueError, match=r"shares in \[0, 1\)"):
        load_prior_map(tmp_path / "bad.pt")
    (tmp_path / "junk.pt").write_bytes(b"not a torch file")
    with pytest.raises(ValueError, match="is not a prior map"):
        load_prior_map(tmp_path / "junk.pt")
