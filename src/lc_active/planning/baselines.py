"""The paper's baseline curtain policies, behind the same ``Planner`` interface as the DP planner.

Frontoparallel curtains (random, fixed depth, max-uncertainty depth) put one control point on every camera
ray at planar depth z: ``(z * d_x / d_z, z)`` for the ray's xz-direction d (the original sampled 1600
points on ``|x| <= z / tan(fov / 2)`` instead, see original_system.md §12.4). Rays whose point falls outside
the laser's FOV get a NaN control point (the laser skips them). They do not use node utilities, so their
``objective`` is NaN and ``node_indices`` None.

The greedy planners walk the ``ConstraintGraph`` (paper §5.4 of the original code): on the first reachable
ray a node of maximal utility, then on every next ray a feasible successor of maximal utility (utilities
compared after the DP's rounding, ``quantise_utilities``); ties broken uniformly at random
(``ties="random"``) or by the smallest laser-angle change (``ties="minvel"``). Where a node has no feasible
successor of finite utility, the walk continues at the next ray's in-FOV node nearest in laser angle (the
original stopped the curtain early); the reported ``feasible`` flags such curtains.
"""

from __future__ import annotations

import torch

from lc_active.geometry.bev import BevGrid
from lc_active.planning.dp import GraphPlanner, quantise_utilities
from lc_active.planning.graph import Plan, Planner
from lc_active.sensors.device import LightCurtainDevice

__all__ = [
    "FixedDepthPlanner",
    "RandomFrontoparallelPlanner",
    "FrontoparallelUncertaintyPlanner",
    "GreedyPlanner",
]


class _Frontoparallel(Planner):
    """Shared profile construction of the frontoparallel baselines."""

    def _frontoparallel(self, depth: torch.Tensor, dtype: torch.dtype) -> Plan:
        """Plan for planar depths (B,) float64 (m): profile (B, T, 2), NaN outside the laser's FOV."""
        d = self.device.ray_directions(depth.device, torch.float64)  # (T, 2)
        profile = depth.view(-1, 1, 1) * (d / d[:, 1:2])
        outside = ~self.device.in_laser_fov(self.device.laser_angle(profile))
        profile = profile.masked_fill(outside.unsqueeze(-1), float("nan"))
        objective = torch.full((depth.shape[0],), float("nan"), dtype=dtype, device=depth.device)
        return self._finish(None, profile, objective)


class FixedDepthPlanner(_Frontoparallel):
    """Frontoparallel curtain at a fixed planar depth ``depth_m`` (paper baselines: 15, 30, 45 m)."""

    def __init__(self, device: LightCurtainDevice, depth_m: float):
        super().__init__(device)
        if depth_m <= 0:
            raise ValueError(f"depth_m must be positive, got {depth_m}")
        self.depth_m = float(depth_m)

    def __str__(self) -> str:
        return f"{type(self).__name__} at {self.depth_m:g} m"

    def plan(self, utilities_map: torch.Tensor, grid: BevGrid, generator: torch.Generator | None = None, scenes=None, cloud=None,
             detections=None) -> Plan:
        depth = torch.full((utilities_map.shape[0],), self.depth_m, dtype=torch.float64, device=utilities_map.device)
        return self._frontoparallel(depth, utilities_map.dtype)


class RandomFrontoparallelPlanner(_Frontoparallel):
    """Frontoparallel curtain at a planar depth drawn uniformly from [depth_min_m, depth_max_m] per map."""

    def __init__(self, device: LightCurtainDevice, depth_min_m: float = 5.0, depth_max_m: float = 60.0):
        super().__init__(device)
        if not 0 < depth_min_m <= depth_max_m:
            raise ValueError(f"need 0 < depth_min_m <= depth_max_m, got {depth_min_m}, {depth_max_m}")
        self.depth_min_m, self.depth_max_m = float(depth_min_m), float(depth_max_m)

    def plan(self, utilities_map: torch.Tensor, grid: BevGrid, generator: torch.Generator | None = None, scenes=None, cloud=None,
             detections=None) -> Plan:
        where = generator.device if generator is not None else utilities_map.device
        u = torch.rand(utilities_map.shape[0], generator=generator, dtype=torch.float64, device=where)
        depth = (self.depth_min_m + (self.depth_max_m - self.depth_min_m) * u).to(utilities_map.device)
        return self._frontoparallel(depth, utilities_map.dtype)


class FrontoparallelUncertaintyPlanner(_Frontoparallel):
    """Frontoparallel curtain at the depth row of maximal summed utility (original ``ParallelMaxEntropy``).

    The map is summed over x for every depth row j, counting only the cells a curtain could sense (centre
    inside the camera's horizontal FOV and the laser's FOV); the curtain goes to the row's depth
    ``z0 + j * dz``, raised to at least ``min_depth_m`` (first row on ties).
    """

    def __init__(self, device: LightCurtainDevice, min_depth_m: float = 5.0):
        super().__init__(device)
        self.min_depth_m = float(min_depth_m)

    def plan(self, utilities_map: torch.Tensor, grid: BevGrid, generator: torch.Generator | None = None, scenes=None, cloud=None,
             detections=None) -> Plan:
        if utilities_map.dim() != 3 or utilities_map.shape[1:] != (grid.nx, grid.nz):
            raise ValueError(f"utility maps must be (B, {grid.nx}, {grid.nz}) for this grid, got {tuple(utilities_map.shape)}")
        dev = utilities_map.device
        x, z = grid.centres(dev, torch.float64)
        xx, zz = torch.meshgrid(x, z, indexing="ij")  # (nx, nz)
        d = self.device.ray_directions(dev, torch.float64)
        slope = xx / zz
        in_camera = (zz > 0) & (slope >= d[0, 0] / d[0, 1]) & (slope <= d[-1, 0] / d[-1, 1])
        in_laser = self.device.in_laser_fov(self.device.laser_angle(torch.stack((xx, zz), -1)))
        mask = in_camera & in_laser
        masked = torch.where(mask, utilities_map, torch.zeros_like(utilities_map))
        row = masked.sum(1).argmax(1)  # (B,) first maximal depth row
        depth = (grid.z0 + grid.dz * row.to(torch.float64)).clamp(min=self.min_depth_m)
        return self._frontoparallel(depth, utilities_map.dtype)


class GreedyPlanner(GraphPlanner):
    """Greedy walk over the constraint graph (original ``GreedyDPTiesRandom`` / ``GreedyDPTiesMinVel``).

    Args:
        device: the light-curtain device.
        ties: ``"random"`` (uniform among equal-utility successors) or ``"minvel"`` (smallest
            laser-angle change; lowest node index among exact equals).
        **kwargs: graph and utility arguments of ``GraphPlanner``.
    """

    def __init__(self, device: LightCurtainDevice, ties: str = "random", **kwargs):
        if ties not in ("random", "minvel"):
            raise ValueError(f"ties must be 'random' or 'minvel', got {ties!r}")
        super().__init__(device, **kwargs)
        self.ties = ties

    def __str__(self) -> str:
        return f"{type(self).__name__} (ties: {self.ties})"

    def _uniform(self, shape, generator, device) -> torch.Tensor:
        where = generator.device if generator is not None else device
        return torch.rand(shape, generator=generator, dtype=torch.float64, device=where).to(device)

    def plan_utilities(self, utilities: torch.Tensor, generator: torch.Generator | None = None) -> Plan:
        graph, u = self._check_utilities(utilities)
        uq = quantise_utilities(u, self.utility_tol).masked_fill(~graph.in_fov, float("-inf"))  # (B, L, N)
        B, L, N = uq.shape
        dev = uq.device
        neg = torch.full((B, 1), float("-inf"), dtype=torch.float64, device=dev)
        first = uq[:, 0]
        if (first.amax(1) == float("-inf")).any():
            raise ValueError("a map has no node of finite utility inside the laser's FOV on the first reachable ray")
        tie0 = first == first.amax(1, keepdim=True)
        node = torch.where(tie0, self._uniform((B, N), generator, dev), -1.0).argmax(1)  # (B,)
        nodes = [node]
        for t in range(L - 1):
            succ = graph.succ_index[t][:, node].T  # (B, W), pad N
            value = torch.cat((uq[:, t + 1], neg), 1).gather(1, succ)
            best = value.amax(1, keepdim=True)
            tie = (value == best) & (best > float("-inf"))
            if self.ties == "random":
                slot = torch.where(tie, self._uniform(tie.shape, generator, dev), -1.0).argmax(1)
            else:
                dtheta2 = graph.dtheta2[t][:, node].T  # (B, W)
                slot = torch.where(tie, dtheta2, float("inf")).argmin(1)
            choice = succ.gather(1, slot.unsqueeze(1)).squeeze(1)
            gap = (graph.theta[t + 1].unsqueeze(0) - graph.theta[t, node].unsqueeze(1)).abs()  # (B, N)
            nearest = gap.masked_fill(~graph.in_fov[t + 1], float("inf")).argmin(1)
            node = torch.where(tie.any(1), choice, nearest)
            nodes.append(node)
        nodes = torch.stack(nodes, 1)
        return self._plan_from_nodes(nodes, self._picked(u, nodes), utilities.dtype)
