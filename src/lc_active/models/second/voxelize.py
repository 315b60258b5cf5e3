"""Voxelisation of a batch of point clouds and the mean-of-points voxel feature encoder (native torch).

Points travel as one tensor ``points (P, 5)`` with columns ``(batch_index, x, y, z, feature)``
(ego frame: x forward, y left, z up, metres; ``feature`` = intensity in [0, 1]) plus an int
``batch_size``. Voxel coordinates follow spconv: ``(batch, iz, iy, ix)`` int32.

Everything is vectorised (``torch.unique`` + sorts + ``index_add_``); there is no loop over points,
voxels or samples. ``torch-scatter`` is not used: ``index_add_`` is the only reduction, and it is
native.

Bad input is defined, not an error:
* rows with a non-finite value in any of the 5 columns, a batch index outside ``[0, batch_size)``
  or a coordinate outside ``[min, max)`` of ``point_cloud_range`` are dropped;
* more than ``max_points_per_voxel`` points in a voxel: the first ones in (optionally shuffled)
  point order are kept (spconv / SECOND ``shuffle_points`` behaviour);
* more than ``max_voxels`` voxels in a sample: the voxels whose first point comes first in that
  order are kept, per sample;
* an empty cloud (or one whose points are all dropped) gives ``V = 0`` voxels.
"""

from __future__ import annotations

from typing import Sequence

import torch
from torch import nn

__all__ = ["Voxelizer", "MeanVFE", "grid_size"]


def grid_size(point_cloud_range: Sequence[float], voxel_size: Sequence[float]) -> tuple[int, int, int]:
    """Number of voxels ``(nx, ny, nz)`` along ego x, y, z: ``round((max - min) / size)``.

    Paper: ([0,-40,-3,70.4,40,1], [0.05,0.05,0.1]) -> (1408, 1600, 40).
    """
    r, v = [float(a) for a in point_cloud_range], [float(a) for a in voxel_size]
    return tuple(int(round((r[i + 3] - r[i]) / v[i])) for i in range(3))  # type: ignore[return-value]


class Voxelizer(nn.Module):
    """Assigns points to voxels; holds no parameters.

    Args:
        point_cloud_range: ``[x_min, y_min, z_min, x_max, y_max, z_max]`` ego metres.
        voxel_size: ``[dx, dy, dz]`` metres.
        max_points_per_voxel: T, points averaged per voxel (paper 5).
        max_voxels_train / max_voxels_eval: per-sample voxel caps in ``train()`` / ``eval()`` mode
            (paper 17000 / 40000).
        shuffle_points: shuffle the point order in training before applying the caps (paper: true).
    """

    def __init__(
        self,
        point_cloud_range: Sequence[float],
        voxel_size: Sequence[float],
        max_points_per_voxel: int = 5,
        max_voxels_train: int = 17000,
        max_voxels_eval: int = 40000,
        shuffle_points: bool = True,
    ) -> None:
        super().__init__()
        self.point_cloud_range = [float(a) for a in point_cloud_range]
        self.voxel_size = [float(a) for a in voxel_size]
        self.grid_size = grid_size(self.point_cloud_range, self.voxel_size)  # (nx, ny, nz)
        self.max_points_per_voxel = int(max_points_per_voxel)
        self.max_voxels_train = int(max_voxels_train)
        self.max_voxels_eval = int(max_voxels_eval)
        self.shuffle_points = bool(shuffle_points)

    @property
    def max_voxels(self) -> int:
        return self.max_voxels_train if self.training else self.max_voxels_eval

    def forward(self, points: torch.Tensor, batch_size: int) -> dict[str, torch.Tensor]:
        """Voxelise.

        Args:
            points: (P, 5) float ``(batch_index, x, y, z, feature)``, ego frame, metres.
            batch_size: B.
        Returns a dict:
            ``point_xyzf`` (P', 4) float, the kept points' ``(x, y, z, feature)``;
            ``point_voxel`` (P',) int64, each kept point's voxel index in ``[0, V)``;
            ``voxel_coords`` (V, 4) int32 ``(batch, iz, iy, ix)``, sorted by batch;
            ``voxel_num_points`` (V,) int64 in ``[1, T]``;
            ``voxels_per_sample`` (B,) int64.
        """
        if points.dim() != 2 or points.shape[1] != 5:
            raise ValueError(f"points must be (P, 5) = (batch_index, x, y, z, feature); got {tuple(points.shape)}")
        device = points.device
        nx, ny, nz = self.grid_size
        lo = torch.tensor(self.point_cloud_range[:3], device=device, dtype=points.dtype)
        hi = torch.tensor(self.point_cloud_range[3:], device=device, dtype=points.dtype)
        vs = torch.tensor(self.voxel_size, device=device, dtype=points.dtype)

        # --- drop invalid rows ------------------------------------------------------------------
        xyz = points[:, 1:4]
        ok = torch.isfinite(points).all(dim=1)
        ok &= (points[:, 0] >= 0) & (points[:, 0] < batch_size)
        ok &= ((xyz >= lo) & (xyz < hi)).all(dim=1)
        pts = points[ok]
        if self.training and self.shuffle_points and pts.shape[0] > 1:
            pts = pts[torch.randperm(pts.shape[0], device=device)]
        n = pts.shape[0]
        b = pts[:, 0].long()
        idx = torch.floor((pts[:, 1:4] - lo) / vs).long()
        hi_idx = torch.tensor([nx - 1, ny - 1, nz - 1], device=device)
        idx = torch.minimum(idx.clamp_min(0), hi_idx)  # guards float rounding at the upper edge
        key = ((b * nz + idx[:, 2]) * ny + idx[:, 1]) * nx + idx[:, 0]  # int64, sorted = (b, z, y, x)

        # --- points -> voxels, cap points per voxel ----------------------------------------------
        uniq, inv = torch.unique(key, return_inverse=True)  # (V0,), (n,)
        v0 = uniq.shape[0]
        inv_sorted, order = torch.sort(inv, stable=True)  # points grouped by voxel, in point order
        counts = torch.bincount(inv, minlength=v0)
        starts = torch.cumsum(counts, 0) - counts
        rank_in_voxel = torch.empty_like(inv)
        rank_in_voxel[order] = torch.arange(n, device=device) - starts[inv_sorted]
        first_point = order[starts] if v0 > 0 else order[:0]  # (V0,) first point (in order) of each voxel

        # --- cap voxels per sample, keeping those whose first point comes first -----------------
        vb = uniq // (nz * ny * nx)
        vorder = torch.argsort(vb * max(n, 1) + first_point)  # by (batch, first point)
        vb_sorted = vb[vorder]
        per_b = torch.bincount(vb_sorted, minlength=batch_size)
        b_starts = torch.cumsum(per_b, 0) - per_b
        rank_in_sample = torch.arange(v0, device=device) - b_starts[vb_sorted]
        keep_sorted = rank_in_sample < self.max_voxels
        kept = vorder[keep_sorted]  # old voxel ids, ordered by (batch, first point)
        new_id = torch.full((v0,), -1, dtype=torch.long, device=device)
        new_id[kept] = torch.arange(kept.shape[0], device=device)

        pv = new_id[inv]
        pmask = (pv >= 0) & (rank_in_voxel < self.max_points_per_voxel)
        lin = uniq[kept]
        coords = torch.stack(
            (lin // (nz * ny * nx), (lin // (ny * nx)) % nz, (lin // nx) % ny, lin % nx), dim=1
        ).to(torch.int32)
        return {
            "point_xyzf": pts[pmask, 1:5],
            "point_voxel": pv[pmask],
            "voxel_coords": coords,
            "voxel_num_points": counts[kept].clamp_max(self.max_points_per_voxel),
            "voxels_per_sample": torch.bincount(vb[kept], minlength=batch_size),
        }


class MeanVFE(nn.Module):
    """SECOND's ``SimpleVoxel``: each voxel's feature is the mean of its (<= T) points' (x, y, z, feature)."""

    def forward(self, vox: dict[str, torch.Tensor]) -> torch.Tensor:
        """``vox`` from :class:`Voxelizer` -> voxel features (V, 4) float (ego metres, intensity)."""
        v = vox["voxel_coords"].shape[0]
        x = vox["point_xyzf"]
        sums = x.new_zeros((v, x.shape[1])).index_add_(0, vox["point_voxel"], x)
        return sums / vox["voxel_num_points"].clamp_min(1).unsqueeze(1).to(x.dtype)
