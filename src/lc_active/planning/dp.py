"""Exact, batched dynamic-programming curtain planners (paper §4.4 and appendix "Hierarchical optimization").

Objective (hierarchical, lexicographic): among all curtains (one node per camera ray, every transition
feasible) maximise the summed node utility ``J = sum_t U[t, n_t]``; among curtains of equal ``J`` choose
the smallest smoothness cost ``S = sum_t (theta[t+1, n_{t+1}] - theta[t, n_t])^2`` (rad^2).

Tolerances (ties are decided by integer arithmetic, never by float equality of accumulated sums):

* every node utility of map b is rounded to a multiple of ``q_b = utility_tol * max_n |U_b|`` (the
  largest finite utility of that map; ``q_b = utility_tol`` for an all-zero map), so two curtains are tied
  exactly when their rounded sums agree, i.e. their sums agree to within ``T * q_b``;
* every squared laser-angle change is rounded to a multiple of ``delta_theta_max^2 / R``, where ``R`` (levels
  per transition, at most 2^20) is the largest value for which the combined key below stays an exact integer
  in float64; for the VKITTI graph (T = 1242, utility_tol = 1e-6) ``R = 5843``.

The two criteria are folded into one exact float64 integer key ``K = Jq * (R (T - 1) + 1) - Sq``, which
orders curtains lexicographically because ``0 <= Sq <= R (T - 1)``. The backward recursion over rays is
``K_t(n) = Uq_t(n) * SCALE + max_{m in succ(t, n)} (K_{t+1}(m) - Cq_t(n, m))``; each node's successors
are one contiguous interval, stored as a window of W slots, so one ray costs a handful of fused tensor ops
over (W, N, B). Infeasible nodes (outside the laser FOV or of utility -inf) carry key ``-inf``. Among
exactly equal keys the lowest window slot (nearest successor) wins.
"""

from __future__ import annotations

import abc
import math
from dataclasses import dataclass

import torch

from lc_active.geometry.bev import BevGrid
from lc_active.planning.graph import ConstraintGraph, InfeasibleCurtainError, Plan, Planner, node_ranges
from lc_active.planning.utilities import INTERPOLATIONS, NodeLookup, node_lookup, node_utilities
from lc_active.sensors.device import LightCurtainDevice

__all__ = ["GraphPlanner", "DPPlanner", "AccelDPPlanner", "quantise_utilities"]

_EXACT_INT = 2.0**53  # float64 represents every integer of smaller magnitude exactly
_MAX_LEVELS = 2**20  # cap on smoothness levels per transition


def quantise_utilities(utilities: torch.Tensor, utility_tol: float) -> torch.Tensor:
    """Round node utilities (B, T, N) to integers in units of ``q_b = utility_tol * max |U_b|``.

    Returns (B, T, N) float64 holding exact integers of magnitude <= round(1 / utility_tol), and
    ``-inf`` where the utility is -inf. Raises on NaN or +inf.
    """
    if not 0 < utility_tol < 1:
        raise ValueError(f"utility_tol must be in (0, 1), got {utility_tol}")
    u = utilities.to(torch.float64)
    if torch.isnan(u).any() or (u == float("inf")).any():
        raise ValueError("node utilities must not be NaN or +inf (use -inf to forbid a node)")
    finite = torch.isfinite(u)
    peak = torch.where(finite, u.abs(), torch.zeros_like(u)).flatten(1).amax(1)
    q = torch.where(peak > 0, utility_tol * peak, torch.full_like(peak, utility_tol))
    return torch.where(finite, torch.round(u / q.view(-1, 1, 1)), u)


def _smoothness_levels(num_rays: int, utility_tol: float) -> int:
    """R, the number of smoothness levels per transition that keeps the lexicographic key exact."""
    if num_rays < 2:
        return 1
    max_jq = num_rays * (round(1 / utility_tol) + 1)  # |sum of rounded utilities| bound
    levels = math.floor((_EXACT_INT / max_jq - 1) / (num_rays - 1))
    if levels < 1:
        raise ValueError(
            f"utility_tol={utility_tol} is too fine for {num_rays} rays: the lexicographic key would not be an "
            "exact float64 integer; use a larger utility_tol"
        )
    return min(levels, _MAX_LEVELS)


def _trace(k0: torch.Tensor, arg: torch.Tensor, window: torch.Tensor) -> torch.Tensor:
    """Follow the stored arg-max slots forward from the best first-layer state.

    Args:
        k0: (S, B) keys of the first layer's states.
        arg: (L-1, S, B) long, best window slot of every state of layers 0..L-2.
        window: (L-1, W, S) long, state index in layer l+1 of every window slot.
    Returns:
        (B, L) long, the chosen state of every layer.
    Raises:
        InfeasibleCurtainError if some map has no finite-key start state.
    """
    top, start = k0.max(0)
    dead = top == float("-inf")
    if dead.any():
        raise InfeasibleCurtainError(
            f"no curtain satisfies the device's limits through nodes of finite utility for map(s) "
            f"{dead.nonzero().flatten().tolist()} (nodes outside the laser FOV or with utility -inf are forbidden)"
        )
    L, B = arg.shape[0] + 1, k0.shape[1]
    succ = torch.gather(window.unsqueeze(-1).expand(-1, -1, -1, B), 1, arg.unsqueeze(1)).squeeze(1)  # (L-1, S, B)
    path = torch.empty(L, 1, B, dtype=torch.long, device=k0.device)
    path[0, 0] = start
    for t in range(L - 1):
        torch.gather(succ[t], 0, path[t], out=path[t + 1])
    return path.view(L, B).T


class GraphPlanner(Planner):
    """Base of the planners that choose one node per ray on the ``ConstraintGraph``.

    Args:
        device: the light-curtain device (shared with the simulator).
        n_nodes, r_min, r_max, spacing: candidate ranges along each camera ray (see ``node_ranges``;
            paper: 80 nodes, 3.0 to 70.4 m, linear).
        interpolation: ``"nearest"`` (paper) or ``"bilinear"`` sampling of the utility map at the nodes.
        outside_map: utility of nodes outside the map (nodes outside the laser FOV are always -inf).
        utility_tol: relative rounding of node utilities that defines ties (see module docstring).

    The graph is built lazily, once per torch device, and cached; so are node lookups per grid.
    """

    def __init__(
        self,
        device: LightCurtainDevice,
        n_nodes: int = 80,
        r_min: float = 3.0,
        r_max: float = 70.4,
        spacing: str = "linear",
        interpolation: str = "nearest",
        outside_map: float = 0.0,
        utility_tol: float = 1e-6,
    ):
        super().__init__(device)
        if interpolation not in INTERPOLATIONS:
            raise ValueError(f"interpolation must be one of {INTERPOLATIONS}, got {interpolation!r}")
        self.ranges = node_ranges(n_nodes, r_min, r_max, spacing)
        self.interpolation = interpolation
        self.outside_map = float(outside_map)
        self.utility_tol = float(utility_tol)
        self.levels = _smoothness_levels(device.num_rays, self.utility_tol)
        self._graphs: dict[torch.device, ConstraintGraph] = {}
        self._blocks: dict[torch.device, ConstraintGraph] = {}
        self._lookups: dict[tuple[BevGrid, torch.device], NodeLookup] = {}

    def graph(self, torch_device=None) -> ConstraintGraph:
        """The constraint graph on ``torch_device`` (built on first use, then cached)."""
        key = torch.empty(0, device=torch_device).device
        if key not in self._graphs:
            self._graphs[key] = ConstraintGraph.build(self.device, self.ranges, key)
        return self._graphs[key]

    def block(self, torch_device=None) -> ConstraintGraph:
        """``graph(torch_device).block()``: the graph on the reachable rays only (cached)."""
        key = torch.empty(0, device=torch_device).device
        if key not in self._blocks:
            self._blocks[key] = self.graph(key).block()
        return self._blocks[key]

    def utilities(self, utilities_map: torch.Tensor, grid: BevGrid) -> torch.Tensor:
        """Node utilities (B, T, N) of maps (B, nx, nz) on ``grid`` (see ``node_utilities``)."""
        graph = self.graph(utilities_map.device)
        key = (grid, utilities_map.device)
        if key not in self._lookups:
            self._lookups[key] = node_lookup(grid, graph.nodes, self.interpolation)
        return node_utilities(utilities_map, grid, graph, self.interpolation, self.outside_map, self._lookups[key])

    def plan(self, utilities_map: torch.Tensor, grid: BevGrid, generator: torch.Generator | None = None) -> Plan:
        return self.plan_utilities(self.utilities(utilities_map, grid), generator)

    @abc.abstractmethod
    def plan_utilities(self, utilities: torch.Tensor, generator: torch.Generator | None = None) -> Plan:
        """Plan from node utilities (B, T, N) directly (-inf forbids a node)."""

    def _check_utilities(self, utilities: torch.Tensor) -> tuple[ConstraintGraph, torch.Tensor]:
        """Validate utilities (B, T, N); return the reachable-ray block graph and the utilities on it."""
        graph = self.graph(utilities.device)
        if utilities.dim() != 3 or utilities.shape[1:] != graph.in_fov.shape:
            raise ValueError(f"node utilities must be (B, {graph.num_rays}, {graph.num_nodes}), got {tuple(utilities.shape)}")
        return self.block(utilities.device), utilities[:, graph.ray_lo : graph.ray_hi + 1]

    def _rewards(self, utilities: torch.Tensor, graph: ConstraintGraph) -> torch.Tensor:
        """(T, N + 1, B) float64 node keys ``Uq * SCALE`` (-inf if forbidden); row N is a -inf pad."""
        uq = quantise_utilities(utilities, self.utility_tol).masked_fill(~graph.in_fov, float("-inf"))
        scale = self.levels * (graph.num_rays - 1) + 1
        pad = torch.full_like(uq[:, :, :1], float("-inf"))
        return (torch.cat((uq, pad), 2) * scale).permute(1, 2, 0).contiguous()

    def _edge_cost(self, dtheta2: torch.Tensor) -> torch.Tensor:
        """Squared laser-angle changes (rad^2) -> integer smoothness costs in [0, R] (float64)."""
        return torch.round(dtheta2 * (self.levels / self.device.delta_theta_max**2))

    def _plan_from_nodes(self, nodes: torch.Tensor, utilities: torch.Tensor) -> Plan:
        """Plan record for the chosen nodes (B, L) long of the reachable rays; utilities (B, T, N)."""
        graph = self.graph(nodes.device)
        B, T = nodes.shape[0], graph.num_rays
        full = torch.full((B, T), -1, dtype=torch.long, device=nodes.device)
        full[:, graph.ray_lo : graph.ray_hi + 1] = nodes
        lit = full >= 0
        rays = torch.arange(T, device=nodes.device)
        profile = graph.nodes[rays, full.clamp(min=0)].masked_fill(~lit.unsqueeze(-1), float("nan"))  # (B, T, 2)
        picked = utilities.gather(2, full.clamp(min=0).unsqueeze(-1)).squeeze(-1).to(torch.float64)
        objective = picked.masked_fill(~lit, 0.0).sum(1)
        return self._finish(full, profile, objective.to(utilities.dtype))


class DPPlanner(GraphPlanner):
    """Exact velocity-limited DP with the paper's hierarchical smoothness tie-break.

    Same arguments as ``GraphPlanner``. ``plan`` raises ``InfeasibleCurtainError`` for a map without any
    feasible curtain.
    """

    def plan_utilities(self, utilities: torch.Tensor, generator: torch.Generator | None = None) -> Plan:
        graph, u = self._check_utilities(utilities)
        rewards = self._rewards(u, graph)  # (T, N+1, B)
        T, N, W, B = graph.num_rays, graph.num_nodes, graph.width, utilities.shape[0]
        window = graph.succ_index  # (T-1, W, N), pad index N
        flat = window.flatten(1)
        cost = self._edge_cost(graph.dtheta2).flatten(1).unsqueeze(-1)  # (T-1, W*N, 1)
        keys = rewards[T - 1].clone()  # (N+1, B): keys of ray t+1 (+ pad row)
        arg = torch.empty(T - 1, N, B, dtype=torch.long, device=utilities.device)
        best = torch.empty(N, B, dtype=torch.float64, device=utilities.device)
        for t in range(T - 2, -1, -1):
            cand = torch.index_select(keys, 0, flat[t])  # (W*N, B)
            cand.sub_(cost[t])
            torch.max(cand.view(W, N, B), 0, out=(best, arg[t]))
            torch.add(best, rewards[t, :N], out=keys[:N])
        nodes = _trace(keys[:N], arg, window)
        return self._plan_from_nodes(nodes, utilities)


@dataclass(frozen=True)
class _PairGraph:
    """Second-order graph: states are feasible transitions (a on ray t, b on ray t+1), layers t = 0..T-2.

    Attributes:
        src, dst: (T-1, S) long, nodes a and b of each state (N for padding states).
        cost: (T-1, S, 1) float64 integer smoothness cost of the transition a -> b.
        window: (T-2, W2, S) long, successor states (b, c) in layer t+1 satisfying the velocity and
            acceleration limits, padding index S.
    """

    src: torch.Tensor
    dst: torch.Tensor
    cost: torch.Tensor
    window: torch.Tensor


class AccelDPPlanner(GraphPlanner):
    """Exact DP under the velocity and the acceleration limit (beyond the paper).

    The acceleration limit is ``|theta_{t+1} - 2 theta_t + theta_{t-1}| <= device.delta2_theta_max``
    (``alpha_max * Delta t^2``); the device must define it. The DP runs over pairs of consecutive nodes,
    whose successors again form contiguous windows (theta is monotone along rays). Same objective,
    tolerances and arguments as ``DPPlanner``; needs T >= 3 camera rays.
    """

    def __init__(self, device: LightCurtainDevice, **kwargs):
        if device.delta2_theta_max is None:
            raise ValueError(
                "AccelDPPlanner needs a device with an acceleration limit (max_angular_acceleration_deg_s2; "
                "the paper's galvo: 5e7 deg/s^2); use DPPlanner otherwise"
            )
        super().__init__(device, **kwargs)
        self._pairs: dict[torch.device, _PairGraph] = {}

    def pair_graph(self, torch_device=None) -> _PairGraph:
        """The second-order graph on ``torch_device`` (built on first use, then cached)."""
        g = self.block(torch_device)
        key = g.nodes.device
        if key not in self._pairs:
            self._pairs[key] = self._build_pairs(g)
        return self._pairs[key]

    def _build_pairs(self, g: ConstraintGraph) -> _PairGraph:
        T, N, W = g.num_rays, g.num_nodes, g.width
        if T < 3:
            raise ValueError(f"AccelDPPlanner needs at least 3 camera rays that reach the laser's FOV, got {T}")
        dev = g.nodes.device
        count = (g.succ_hi - g.succ_lo + 1).clamp(min=0)  # (T-1, N) states per (t, a)
        offset = count.cumsum(1) - count
        S = max(1, int(count.sum(1).max()))
        t_i, w_i, a_i = (torch.arange(W, device=dev).view(1, W, 1) < count.unsqueeze(1)).nonzero(as_tuple=True)
        ids = offset[t_i, a_i] + w_i
        b_i = g.succ_lo[t_i, a_i] + w_i
        src = torch.full((T - 1, S), N, dtype=torch.long, device=dev)
        dst = torch.full((T - 1, S), N, dtype=torch.long, device=dev)
        src[t_i, ids] = a_i
        dst[t_i, ids] = b_i
        d2 = torch.zeros(T - 1, S, dtype=torch.float64, device=dev)
        d2[t_i, ids] = (g.theta[t_i + 1, b_i] - g.theta[t_i, a_i]).square()

        # successors of state (a, b) in layer t: states (b, c) of layer t+1 with c in b's velocity interval
        # and |(theta_c - theta_b) - (theta_b - theta_a)| <= d2max (the rule of check_profile).
        d2max = self.device.delta2_theta_max
        theta_pad = torch.cat((g.theta, torch.full_like(g.theta[:, :1], float("nan"))), 1)  # (T, N+1)
        ta = torch.gather(theta_pad[:-2], 1, src[:-1])  # (T-2, S)
        tb = torch.gather(theta_pad[1:-1], 1, dst[:-1])
        step = tb - ta
        key = (g.direction * g.theta[2:]).contiguous()  # (T-2, N), increasing
        target = g.direction * (tb + step)
        c_lo = torch.searchsorted(key, (target - d2max - 1e-12).nan_to_num(float("inf")).contiguous(), side="left")
        c_hi = torch.searchsorted(key, (target + d2max + 1e-12).nan_to_num(float("-inf")).contiguous(), side="right") - 1
        b_safe = dst[:-1].clamp(max=N - 1)
        v_lo = torch.gather(g.succ_lo[1:], 1, b_safe)
        v_hi = torch.gather(g.succ_hi[1:], 1, b_safe)
        start = torch.maximum(c_lo, v_lo)
        stop = torch.minimum(c_hi, v_hi)
        W2 = max(1, int((stop - start + 1).max()))
        c = start.unsqueeze(1) + torch.arange(W2, device=dev).view(1, W2, 1)  # (T-2, W2, S)
        c_safe = c.clamp(0, N - 1)
        tc = torch.gather(g.theta[2:].unsqueeze(1).expand(-1, W2, -1), 2, c_safe)
        accel_ok = ((tc - tb.unsqueeze(1)) - step.unsqueeze(1)).abs() <= d2max
        valid = (dst[:-1] < N).unsqueeze(1) & (c <= v_hi.unsqueeze(1)) & accel_ok
        nxt = torch.gather(offset[1:], 1, b_safe).unsqueeze(1) + (c - v_lo.unsqueeze(1))
        window = torch.where(valid, nxt, torch.full_like(nxt, S))
        return _PairGraph(src, dst, self._edge_cost(d2).unsqueeze(-1), window)

    def plan_utilities(self, utilities: torch.Tensor, generator: torch.Generator | None = None) -> Plan:
        graph, u = self._check_utilities(utilities)
        pg = self.pair_graph(utilities.device)
        rewards = self._rewards(u, graph)  # (T, N+1, B)
        T, B = graph.num_rays, utilities.shape[0]
        S, W2 = pg.src.shape[1], pg.window.shape[1]
        flat = pg.window.flatten(1)  # (T-2, W2*S)
        keys = torch.full((S + 1, B), float("-inf"), dtype=torch.float64, device=utilities.device)
        last = T - 2
        keys[:S] = torch.index_select(rewards[last], 0, pg.src[last]) + torch.index_select(rewards[T - 1], 0, pg.dst[last]) - pg.cost[last]
        arg = torch.empty(T - 2, S, B, dtype=torch.long, device=utilities.device)
        best = torch.empty(S, B, dtype=torch.float64, device=utilities.device)
        for t in range(T - 3, -1, -1):
            cand = torch.index_select(keys, 0, flat[t])  # (W2*S, B)
            torch.max(cand.view(W2, S, B), 0, out=(best, arg[t]))
            own = torch.index_select(rewards[t], 0, pg.src[t]).sub_(pg.cost[t])
            torch.add(best, own, out=keys[:S])
        states = _trace(keys[:S], arg, pg.window)  # (B, T-1)
        nodes = torch.cat((pg.src.gather(1, states.T).T, pg.dst[last][states[:, -1:]]), 1)
        return self._plan_from_nodes(nodes, utilities)
