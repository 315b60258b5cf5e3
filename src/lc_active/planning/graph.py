"""The light-curtain constraint graph and the interface shared by every curtain planner.

Frame and units: camera frame (x right, z forward, metres); laser angles in radians (see
``lc_active.sensors.device``). Camera rays are indexed ``t = 0..T-1`` left to right (image columns);
each ray carries ``N`` candidate nodes at increasing range ``ranges[0] < ... < ranges[N-1]``.

A curtain is one node per ray. Consecutive nodes ``(t, n) -> (t+1, m)`` form a feasible transition iff
both lie inside the laser's field of view and ``|theta[t+1, m] - theta[t, n]| <= delta_theta_max``
(the galvanometer's velocity limit, ``omega_max * Delta t``). Along one camera ray the laser angle is
strictly monotone in range, so the feasible successors of a node are one contiguous interval of node
indices ``[succ_lo, succ_hi]`` on the next ray; the graph stores them as a fixed-width window of ``W``
slots per node. Monotonicity (and the resulting contiguity of the in-FOV nodes) is verified when the
graph is built.

Rays the laser cannot reach: with the VKITTI preset (camera 81.16 deg, laser FOV 80 deg, laser 3 m to the
right) the 52 left-most camera rays have no node inside the laser's FOV at any range up to 70.4 m. Such
rays are *skipped*: planners give them a NaN control point (the device's convention for "a ray the laser
skips") and node index -1; the device's feasibility rule treats them as dark (``check_profile``).
The reachable rays must form one contiguous block ``ray_lo..ray_hi``; this is verified too.
"""

from __future__ import annotations

import abc
from dataclasses import dataclass

import torch

from lc_active.geometry.bev import BevGrid
from lc_active.sensors.device import LightCurtainDevice

__all__ = ["ConstraintGraph", "Plan", "Planner", "InfeasibleCurtainError", "node_ranges"]

# Widening (radians) of the searchsorted bounds before the exact |dtheta| test, so that rounding in
# theta +- delta_theta_max can never drop a feasible successor from the window.
_SEARCH_SLACK = 1e-12


def _first_and_count(valid: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """First True slot and number of True slots along dim 1 of a bool (L, W, S) tensor whose True slots
    are contiguous (verified: fails loudly otherwise)."""
    count = valid.sum(1)
    first = valid.to(torch.int8).argmax(1)
    slot = torch.arange(valid.shape[1], device=valid.device).view(1, -1, 1)
    expect = (slot >= first.unsqueeze(1)) & (slot < (first + count).unsqueeze(1))
    if not torch.equal(valid, expect):
        raise ValueError("feasible successors are not contiguous although the laser angle is monotone along rays")
    return first, count


class InfeasibleCurtainError(ValueError):
    """No curtain satisfies the device's limits through nodes of finite utility."""


@dataclass(frozen=True)
class Plan:
    """A batch of planned curtains.

    Attributes:
        node_indices: (B, T) long, the chosen node on every camera ray, -1 on skipped rays (graph-based
            planners), or None.
        profile: (B, T, 2) float64, camera-frame (x, z) control points in metres, exactly one per camera
            ray, left to right (``LightCurtainDevice.profile_from_ranges`` layout); NaN on rays the laser
            skips.
        objective: (B,) summed node utility of the curtain (dtype of the utilities); NaN for planners that
            do not work on the graph's node utilities.
        feasible: (B,) bool, the device's feasibility rule (``LightCurtainDevice.check_profile``).
    """

    node_indices: torch.Tensor | None
    profile: torch.Tensor
    objective: torch.Tensor
    feasible: torch.Tensor


class Planner(abc.ABC):
    """Common interface of all curtain planners.

    ``needs_detections``: the planner reads the detector's current detections (``plan(..., detections=)``); the
    loop then decodes them at every planning step even when it would not (training, ``detect_every_step=False``).
    """

    needs_detections: bool = False

    def __init__(self, device: LightCurtainDevice):
        self.device = device

    def __str__(self) -> str:
        """What places the curtains, for titles: the class name, and where planners of one class differ, what sets
        them apart (e.g. ``FixedDepthPlanner at 30 m``)."""
        return type(self).__name__

    @abc.abstractmethod
    def plan(self, utilities_map: torch.Tensor, grid: BevGrid, generator: torch.Generator | None = None, scenes=None, cloud=None,
             detections=None) -> Plan:
        """Plan one curtain per map.

        Args:
            utilities_map: (B, nx, nz) bird's-eye utility (e.g. uncertainty) on ``grid``; any float dtype.
                Computation happens on its torch device.
            grid: the regular camera-xz grid of the map (cell (i, j) centred at (x0 + i dx, z0 + j dz)).
            generator: randomness for stochastic planners (ignored by deterministic ones).
            scenes: the batch's scenes (``SceneBatch``: depth, GT boxes and names per sample), handed over
                by the loop; only planners that place curtains from ground truth (the oracle) read them.
            cloud: (P, 5) the curtain returns fused so far ``(batch_index, x, y, z, feature)``, ego frame (the
                loop's); only the oracle reads it (to spend each curtain on the objects earlier curtains missed).
            detections: B dicts ``boxes`` (D_b, 7) ego and ``scores`` (D_b,) (``SECOND.predict``): what the detector
                finds in the cloud this curtain is planned from; only the error oracle reads it (its targets are
                the detector's current errors), and the loop passes it to planners with ``needs_detections``.
        """

    def _finish(self, node_indices, profile, objective) -> Plan:
        return Plan(node_indices, profile, objective, self.device.check_profile(profile).feasible)


def node_ranges(n_nodes: int, r_min: float, r_max: float, spacing: str = "linear") -> torch.Tensor:
    """Candidate ranges (N,) float64 in metres along every camera ray.

    ``spacing="linear"``: uniform in range (paper: 80 nodes from 3.0 to 70.4 m, 0.853 m apart);
    ``"inverse"``: uniform in 1/range (denser near the sensor, matching the triangulation error).
    """
    if n_nodes < 1 or not 0 < r_min <= r_max or (n_nodes > 1 and r_min == r_max):
        raise ValueError(f"need n_nodes >= 1 and 0 < r_min < r_max, got {n_nodes}, {r_min}, {r_max}")
    if spacing == "linear":
        return torch.linspace(r_min, r_max, n_nodes, dtype=torch.float64)
    if spacing == "inverse":
        return 1.0 / torch.linspace(1.0 / r_min, 1.0 / r_max, n_nodes, dtype=torch.float64)
    raise ValueError(f"spacing must be 'linear' or 'inverse', got {spacing!r}")


@dataclass(frozen=True)
class ConstraintGraph:
    """Nodes and feasible transitions of the velocity-limited curtain graph (all tensors on one device).

    Attributes:
        ranges: (N,) float64 candidate ranges (m) along each camera ray.
        nodes: (T, N, 2) float64 node positions (x, z) in the camera frame (m).
        theta: (T, N) float64 laser angle of every node (rad).
        in_fov: (T, N) bool, node inside the laser's FOV (a contiguous run of nodes on every ray).
        succ_lo, succ_hi: (T-1, N) long, the feasible successors of node (t, n) are the nodes
            ``succ_lo[t, n] .. succ_hi[t, n]`` (inclusive) of ray t+1; empty when ``succ_lo > succ_hi``.
        succ_index: (T-1, W, N) long, window slot w of node (t, n): ``succ_lo + w`` if
            ``w <= succ_hi - succ_lo``, else N (a padding index); W = the largest number of successors.
        dtheta2: (T-1, W, N) float64, squared laser-angle change of each window edge (rad^2; 0 if padded).
        delta_theta_max: the velocity limit per camera column (rad).
        direction: +1 if the laser angle increases with range along every ray, -1 if it decreases.
        ray_lo, ray_hi: first and last camera ray with a node inside the laser's FOV; the rays outside
            this block are skipped.
    """

    ranges: torch.Tensor
    nodes: torch.Tensor
    theta: torch.Tensor
    in_fov: torch.Tensor
    succ_lo: torch.Tensor
    succ_hi: torch.Tensor
    succ_index: torch.Tensor
    dtheta2: torch.Tensor
    delta_theta_max: float
    direction: int
    ray_lo: int
    ray_hi: int

    @property
    def num_rays(self) -> int:
        return self.nodes.shape[0]

    @property
    def num_nodes(self) -> int:
        return self.nodes.shape[1]

    @property
    def width(self) -> int:
        """W, the number of window slots per node."""
        return self.succ_index.shape[1]

    @classmethod
    def build(cls, device: LightCurtainDevice, ranges: torch.Tensor, torch_device=None) -> "ConstraintGraph":
        """Build the graph for ``device`` with candidate ``ranges`` (N,) (m), on ``torch_device``.

        Raises ``ValueError`` if the laser angle is not strictly monotone in range along every ray (in
        one common direction) or the in-FOV nodes of a ray are not contiguous: the interval
        representation of the transitions would be wrong for such a device.
        """
        ranges = ranges.to(torch_device, torch.float64)
        if ranges.dim() != 1 or ranges.numel() < 1 or (ranges.diff() <= 0).any():
            raise ValueError("ranges must be a non-empty, strictly increasing 1-D tensor")
        T, N = device.num_rays, ranges.numel()
        nodes = device.profile_from_ranges(ranges.unsqueeze(1).expand(N, T)).transpose(0, 1).contiguous()  # (T, N, 2)
        theta = device.laser_angle(nodes)  # (T, N)
        in_fov = device.in_laser_fov(theta)

        direction = 1
        if N > 1:
            step = theta.diff(dim=1)
            inc, dec = (step > 0).all(1), (step < 0).all(1)
            if dec.all():
                direction = -1
            elif not inc.all():
                majority = inc if inc.sum() >= dec.sum() else dec
                raise ValueError(
                    "the laser angle is not strictly monotone in range along every camera ray in one common "
                    f"direction (first offending ray: {int((~majority).nonzero()[0])}); the interval graph "
                    "needs a laser that lies off every camera ray"
                )
        count = in_fov.sum(1)
        first = torch.where(count > 0, in_fov.to(torch.int8).argmax(1), torch.zeros_like(count))
        idx = torch.arange(N, device=ranges.device)
        contiguous = (in_fov == ((idx >= first[:, None]) & (idx < (first + count)[:, None]))).all()
        if not contiguous:
            raise ValueError("the in-FOV nodes of some camera ray are not contiguous; check the laser FOV")
        reachable = (count > 0).nonzero().flatten()
        if reachable.numel() == 0:
            raise ValueError("no node of any camera ray lies inside the laser's FOV: check laser pose, FOV and ranges")
        ray_lo, ray_hi = int(reachable[0]), int(reachable[-1])
        if reachable.numel() != ray_hi - ray_lo + 1:
            raise ValueError("the camera rays that reach the laser's FOV are not contiguous; check the device")

        dmax = device.delta_theta_max
        key = (direction * theta).contiguous()  # increasing along every ray; key_m - key_n = +-(theta_m - theta_n)
        src, nxt = key[:-1], key[1:].contiguous()
        # successors m of node n: key_m - key_n in [-dmax, dmax], a contiguous run since key is increasing;
        # searchsorted on slightly widened bounds, then one exact step with check_profile's own comparison
        lo = torch.searchsorted(nxt, (src - dmax - _SEARCH_SLACK).contiguous(), side="left")
        hi = torch.searchsorted(nxt, (src + dmax + _SEARCH_SLACK).contiguous(), side="right") - 1
        lo = lo + (torch.gather(nxt, 1, lo.clamp(max=N - 1)) - src < -dmax).long()
        hi = hi - (torch.gather(nxt, 1, hi.clamp(min=0)) - src > dmax).long()
        before = torch.gather(nxt, 1, (lo - 1).clamp(0, N - 1)) - src
        after = torch.gather(nxt, 1, (hi + 1).clamp(0, N - 1)) - src
        if (((lo > 0) & (lo <= N - 1) & (before >= -dmax)) | ((hi < N - 1) & (hi >= 0) & (after <= dmax))).any():
            raise ValueError("successor intervals could not be resolved exactly (nodes closer than 1e-12 rad?)")
        # in-FOV nodes of ray t+1 form the run first..first+count-1; sources outside the FOV have none
        lo = torch.maximum(lo, first[1:].unsqueeze(1))
        hi = torch.minimum(hi, (first + count - 1)[1:].unsqueeze(1))
        hi = torch.where(in_fov[:-1], hi, lo - 1)
        succ_lo, succ_hi = lo, torch.maximum(hi, lo - 1)
        n_valid = succ_hi - succ_lo + 1
        W = max(1, int(n_valid.max())) if T > 1 else 1
        slot = torch.arange(W, device=ranges.device).view(1, W, 1)
        used = slot < n_valid.unsqueeze(1)
        succ_index = torch.where(used, succ_lo.unsqueeze(1) + slot, N)
        dtheta = torch.gather(theta[1:].unsqueeze(1).expand(-1, W, -1), 2, succ_index.clamp(max=N - 1)) - theta[:-1].unsqueeze(1)
        dtheta2 = torch.where(used, dtheta.square(), 0.0)
        return cls(ranges, nodes, theta, in_fov, succ_lo, succ_hi, succ_index, dtheta2, dmax, direction, ray_lo, ray_hi)

    def block(self) -> "ConstraintGraph":
        """The graph restricted to the reachable rays ``ray_lo..ray_hi`` (re-indexed from 0)."""
        lo, hi = self.ray_lo, self.ray_hi
        return ConstraintGraph(
            self.ranges, self.nodes[lo : hi + 1], self.theta[lo : hi + 1], self.in_fov[lo : hi + 1],
            self.succ_lo[lo:hi], self.succ_hi[lo:hi], self.succ_index[lo:hi], self.dtheta2[lo:hi],
            self.delta_theta_max, self.direction, 0, hi - lo,
        )
