import math

import pytest
import torch

from lc_active.geometry.bev import BevGrid
from lc_active.geometry.camera import PinholeCamera
from lc_active.planning.dp import DPPlanner
from lc_active.planning.graph import ConstraintGraph, node_ranges
from lc_active.planning.utilities import node_lookup, node_utilities
from lc_active.sensors.device import LightCurtainDevice


@pytest.mark.parametrize("seed", range(6))
def test_windows_are_exactly_the_feasible_successors(tiny, seed):
    device = tiny[0](5, 5, seed)
    g = ConstraintGraph.build(device, node_ranges(5, 2.0, 12.0))
    dmax = device.delta_theta_max
    for t in range(4):
        for n in range(5):
            expect = {m for m in range(5) if g.in_fov[t, n] and g.in_fov[t + 1, m] and abs(g.theta[t + 1, m] - g.theta[t, n]) <= dmax}
            got = {int(m) for m in g.succ_index[t, :, n] if m < 5}
            assert got == expect
            assert got == set(range(int(g.succ_lo[t, n]), int(g.succ_hi[t, n]) + 1))
            for w in range(g.width):
                m = int(g.succ_index[t, w, n])
                if m < 5:
                    assert float(g.dtheta2[t, w, n]) == pytest.approx(float(g.theta[t + 1, m] - g.theta[t, n]) ** 2)
    assert g.direction == (1 if device.laser_x > 0 else -1)


def test_vkitti_graph(vkitti_device):
    g = ConstraintGraph.build(vkitti_device, node_ranges(80, 3.0, 70.4))
    assert g.nodes.shape == (1242, 80, 2) and g.width == 15 and g.direction == 1  # at most 15 feasible successors
    # 52 left-most rays never meet the 80 deg laser wedge of a laser 3 m to the right
    assert (g.ray_lo, g.ray_hi) == (52, 1241)
    assert math.degrees(g.delta_theta_max) == pytest.approx(0.21)
    assert torch.allclose(g.nodes.norm(dim=-1), g.ranges.expand(1242, 80))


def test_non_monotone_device_fails_loudly():
    cam = PinholeCamera(5, 4, 2.0, 2.0, 2.5, 2.0)  # column 2 looks straight ahead (x = 0)
    device = LightCurtainDevice(cam, laser_x=0.0, laser_z=-1.0)  # the laser sits on that ray
    with pytest.raises(ValueError, match="not strictly monotone"):
        ConstraintGraph.build(device, node_ranges(4, 2.0, 10.0))


def test_node_ranges():
    assert torch.allclose(node_ranges(80, 3.0, 70.4).diff(), torch.full((79,), 67.4 / 79, dtype=torch.float64))
    inv = node_ranges(5, 2.0, 10.0, "inverse")
    assert inv[0] == pytest.approx(2.0) and inv[-1] == pytest.approx(10.0)
    assert torch.allclose((1 / inv).diff(), (1 / inv).diff()[0].expand(4))
    with pytest.raises(ValueError):
        node_ranges(5, 2.0, 10.0, "log")


def test_graph_cached_per_torch_device(tiny):
    p = DPPlanner(tiny[0](4, 3, 0), n_nodes=3, r_min=2.0, r_max=12.0)
    assert p.graph() is p.graph("cpu") and p.block() is p.block()


def test_node_utilities_nearest_bilinear_and_special_values(tiny):
    device = tiny[0](5, 4, 2, fov_deg=100.0)
    g = ConstraintGraph.build(device, node_ranges(4, 2.0, 12.0))
    grid = BevGrid(x0=-4.0, z0=1.0, dx=0.5, dz=0.5, nx=17, nz=17)  # covers x in [-4.25, 4.25], z in [0.75, 9.25]
    x, z = grid.centres(dtype=torch.float64)
    linear = (0.3 * x[:, None] - 0.2 * z[None, :] + 1.0).unsqueeze(0)  # bilinear interpolation is exact
    near = node_utilities(linear, grid, g, "nearest")
    bil = node_utilities(linear, grid, g, "bilinear")
    nx_, nz_ = g.nodes[..., 0], g.nodes[..., 1]
    inside = (nx_ >= -4.25) & (nx_ < 4.25) & (nz_ >= 0.75) & (nz_ < 9.25)
    in_hull = (nx_.abs() <= 4.0) & (nz_ >= 1.0) & (nz_ <= 9.0)
    ok = g.in_fov & in_hull
    assert ok.any() and (g.in_fov & ~inside).any()
    assert torch.allclose(bil[0][ok], (0.3 * nx_ - 0.2 * nz_ + 1.0)[ok])
    i = torch.floor((nx_ + 4.0) / 0.5 + 0.5).long()
    j = torch.floor((nz_ - 1.0) / 0.5 + 0.5).long()
    sel = g.in_fov & inside
    assert torch.equal(near[0][sel], linear[0][i[sel], j[sel]])
    for u in (near, bil):
        assert (u[0][~g.in_fov] == float("-inf")).all()
        assert (u[0][g.in_fov & ~inside] == 0).all()
    assert (node_utilities(linear, grid, g, "nearest", outside_map=-2.0)[0][g.in_fov & ~inside] == -2.0).all()
    lookup = node_lookup(grid, g.nodes, "bilinear")
    assert torch.equal(node_utilities(linear, grid, g, "bilinear", lookup=lookup), bil)
    with pytest.raises(ValueError, match="interpolation"):
        node_lookup(grid, g.nodes, "cubic")
    with pytest.raises(ValueError, match=r"\(B, 17, 17\)"):
        node_utilities(linear[:, :5], grid, g)
