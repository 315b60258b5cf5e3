"""Node utilities: sample a bird's-eye utility (uncertainty) map at the constraint graph's nodes.

Values assigned to special nodes (explicit, the original mixed 0 and -inf between its planners):

* a node **outside the laser's field of view** gets ``-inf``: no planner can ever choose it;
* a node **outside the map** (beyond the outer edges of the grid's cells) gets ``outside_map``
  (default 0.0, as in the paper: there is nothing known to be uncertain there, but the node is usable).

The map is "inside" on exactly the union of its cells, ``grid.extent()``, for both interpolation modes.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

from lc_active.geometry.bev import BevGrid
from lc_active.planning.graph import ConstraintGraph

__all__ = ["NodeLookup", "node_lookup", "node_utilities", "INTERPOLATIONS"]

INTERPOLATIONS = ("nearest", "bilinear")


@dataclass(frozen=True)
class NodeLookup:
    """Precomputed sampling of a grid at fixed points (reusable for every map on the same grid).

    Attributes:
        index: (K, P) long indices into a map flattened as ``values.flatten(-2)`` (``i * nz + j``);
            K = 1 (nearest) or 4 (bilinear); P = number of points.
        weight: (K, P) float64 interpolation weights (sum to 1 inside the map).
        inside: (P,) bool, the point lies inside the map's extent.
    """

    index: torch.Tensor
    weight: torch.Tensor
    inside: torch.Tensor

    def sample(self, values: torch.Tensor, outside_map: float) -> torch.Tensor:
        """Maps (B, nx, nz) -> samples (B, P) in the maps' dtype; ``outside_map`` where not inside."""
        flat = values.flatten(1)
        w = self.weight.to(values.dtype)
        terms = flat[:, self.index] * w
        out = torch.where(w > 0, terms, torch.zeros_like(terms)).sum(1)  # a -inf cell with weight 0 adds 0, not NaN
        return torch.where(self.inside, out, torch.full_like(out, outside_map))


def node_lookup(grid: BevGrid, points_xz: torch.Tensor, interpolation: str = "nearest") -> NodeLookup:
    """Sampling of ``grid`` at camera-frame points (..., 2) (x, z) in metres, flattened to P points.

    ``"nearest"``: the cell whose centre is nearest (``round((x - x0) / dx)``), as in the paper.
    ``"bilinear"``: bilinear between the four surrounding cell centres, clamped to the edge cells in the
    outer half-cell.
    """
    if interpolation not in INTERPOLATIONS:
        raise ValueError(f"interpolation must be one of {INTERPOLATIONS}, got {interpolation!r}")
    p = points_xz.reshape(-1, 2).to(torch.float64)
    fx = (p[:, 0] - grid.x0) / grid.dx  # fractional cell coordinates; cell centres at integers
    fz = (p[:, 1] - grid.z0) / grid.dz
    inside = (fx >= -0.5) & (fx < grid.nx - 0.5) & (fz >= -0.5) & (fz < grid.nz - 0.5)
    if interpolation == "nearest":
        i = torch.floor(fx + 0.5).clamp(0, grid.nx - 1).long()
        j = torch.floor(fz + 0.5).clamp(0, grid.nz - 1).long()
        return NodeLookup((i * grid.nz + j).unsqueeze(0), torch.ones(1, p.shape[0], dtype=torch.float64, device=p.device), inside)
    fx = fx.clamp(0, grid.nx - 1)
    fz = fz.clamp(0, grid.nz - 1)
    i0 = torch.floor(fx).clamp(max=max(grid.nx - 2, 0)).long()
    j0 = torch.floor(fz).clamp(max=max(grid.nz - 2, 0)).long()
    i1 = (i0 + 1).clamp(max=grid.nx - 1)
    j1 = (j0 + 1).clamp(max=grid.nz - 1)
    wx, wz = fx - i0, fz - j0
    index = torch.stack((i0 * grid.nz + j0, i0 * grid.nz + j1, i1 * grid.nz + j0, i1 * grid.nz + j1))
    weight = torch.stack(((1 - wx) * (1 - wz), (1 - wx) * wz, wx * (1 - wz), wx * wz))
    return NodeLookup(index, weight, inside)


def node_utilities(
    values: torch.Tensor,
    grid: BevGrid,
    graph: ConstraintGraph,
    interpolation: str = "nearest",
    outside_map: float = 0.0,
    lookup: NodeLookup | None = None,
) -> torch.Tensor:
    """Utilities (B, T, N) of the graph's nodes from bird's-eye maps.

    Args:
        values: (B, nx, nz) utility maps on ``grid`` (float; NaN not allowed; -inf marks forbidden cells).
        grid: the maps' grid on the camera xz-plane.
        graph: the constraint graph (on the maps' torch device).
        interpolation: ``"nearest"`` (paper) or ``"bilinear"``.
        outside_map: utility of nodes outside the map (default 0).
        lookup: a cached ``node_lookup(grid, graph.nodes, interpolation)`` (computed if None).
    Returns:
        (B, T, N) in ``values``' dtype; ``-inf`` at nodes outside the laser's FOV.
    """
    if values.dim() != 3 or values.shape[1:] != (grid.nx, grid.nz):
        raise ValueError(f"utility maps must be (B, {grid.nx}, {grid.nz}) for this grid, got {tuple(values.shape)}")
    if torch.isnan(values).any():
        raise ValueError("utility maps contain NaN")
    if lookup is None:
        lookup = node_lookup(grid, graph.nodes, interpolation)
    T, N = graph.in_fov.shape
    u = lookup.sample(values, outside_map).view(-1, T, N)
    return u.masked_fill(~graph.in_fov, float("-inf"))
