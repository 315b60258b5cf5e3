"""Tiny devices and a brute-force reference for the planner tests."""

from __future__ import annotations

import math

import pytest
import torch

from lc_active.geometry.camera import PinholeCamera
from lc_active.planning.dp import quantise_utilities
from lc_active.planning.graph import node_ranges
from lc_active.sensors.device import LightCurtainDevice


def make_tiny_device(T, N, seed, accel=False, fov_deg=None, r_min=2.0, r_max=12.0):
    """A small camera (T rays) and a laser whose limits admit many but not all transitions.

    The velocity limit is a random quantile (0.4 .. 0.8) of all |dtheta| between consecutive rays; the
    acceleration limit (if ``accel``) a random quantile of second differences along feasible triples.
    The laser FOV (unless given) excludes some nodes.
    """
    g = torch.Generator().manual_seed(seed)
    rnd = lambda a, b: a + (b - a) * float(torch.rand((), generator=g))  # noqa: E731
    cam = PinholeCamera.from_hfov(T, 4, rnd(40.0, 90.0))
    laser_x = rnd(0.5, 3.0) * (1 if seed % 2 else -1)
    fov = fov_deg if fov_deg is not None else rnd(70.0, 120.0)
    base = LightCurtainDevice(cam, laser_x=laser_x, laser_fov_deg=fov)
    ranges = node_ranges(N, r_min, r_max)
    nodes = base.profile_from_ranges(ranges.unsqueeze(1).expand(N, T)).transpose(0, 1)
    theta = base.laser_angle(nodes)  # (T, N)
    if T > 1:
        steps = (theta[1:, None, :] - theta[:-1, :, None]).abs().flatten()
        limit = float(torch.quantile(steps, rnd(0.4, 0.8)))
    else:
        limit = 0.1
    kwargs = dict(laser_x=laser_x, laser_fov_deg=fov, max_angular_velocity_deg_s=math.degrees(limit) / base.column_time_s)
    if accel:
        a = theta[:-2, :, None, None]
        b = theta[1:-1, None, :, None]
        c = theta[2:, None, None, :]
        ok = ((b - a).abs() <= limit) & ((c - b).abs() <= limit)
        second = ((c - b) - (b - a)).abs()[ok]
        d2 = float(torch.quantile(second, rnd(0.3, 0.7))) if second.numel() else 0.1
        kwargs["max_angular_acceleration_deg_s2"] = math.degrees(d2) / base.column_time_s**2
    return LightCurtainDevice(cam, **kwargs)


def tiny_utilities(B, T, N, seed, kind):
    """(B, T, N) utilities: 'ties' = multiples of 0.5 in [0, 1] (many exact ties), 'float' = U[0, 1);
    both with ~10 % of nodes forbidden (-inf)."""
    g = torch.Generator().manual_seed(1000 + seed)
    if kind == "ties":
        u = torch.randint(0, 3, (B, T, N), generator=g).double() * 0.5
    else:
        u = torch.rand(B, T, N, generator=g, dtype=torch.float64)
    forbid = torch.rand(B, T, N, generator=g) < 0.1
    return u.masked_fill(forbid, float("-inf")).float()


def brute_force(planner, utilities, accel=False):
    """Reference optimum by enumerating every curtain on the reachable rays.

    Returns a list over maps of None (no feasible curtain) or (best rounded sum, best float sum,
    min smoothness among the optima) with the float sum / smoothness in float64.
    """
    graph, block = planner.graph(), planner.block()
    L, N = block.in_fov.shape
    u = utilities[:, graph.ray_lo : graph.ray_hi + 1].double()
    uq = quantise_utilities(u, planner.utility_tol).masked_fill(~block.in_fov, float("-inf"))
    paths = torch.cartesian_prod(*[torch.arange(N)] * L) if L > 1 else torch.arange(N).unsqueeze(1)
    rays = torch.arange(L)
    th = block.theta[rays, paths]
    dth = th.diff(dim=1)
    ok = block.in_fov[rays, paths].all(1) & (dth.abs() <= planner.device.delta_theta_max).all(1)
    if accel:
        ok &= (dth.diff(dim=1).abs() <= planner.device.delta2_theta_max).all(1)
    smooth = dth.square().sum(1)
    out = []
    for b in range(u.shape[0]):
        score = uq[b, rays, paths].sum(1)
        valid = ok & torch.isfinite(score)
        if not valid.any():
            out.append(None)
            continue
        best = score[valid].max()
        opt = valid & (score == best)
        out.append((float(best), float(u[b, rays, paths].sum(1)[opt][0]), float(smooth[opt].min())))
    return out


@pytest.fixture(params=["native", "torch"])
def backend(request, monkeypatch):
    """Run a test with the compiled CPU kernel and with the TorchScript recursion."""
    monkeypatch.setenv("LC_ACTIVE_NATIVE", "1" if request.param == "native" else "0")
    return request.param


@pytest.fixture
def tiny():
    """Helpers: (make_tiny_device, tiny_utilities, brute_force)."""
    return make_tiny_device, tiny_utilities, brute_force


@pytest.fixture(scope="session")
def vkitti_device():
    """The paper's VKITTI device (laser 3 m right, 14000 deg/s, 15 us per column, 5e7 deg/s^2)."""
    return LightCurtainDevice(PinholeCamera.from_hfov(1242, 375, 81.16352842604304), max_angular_acceleration_deg_s2=5e7)
