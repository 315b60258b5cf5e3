"""SpMiddleFHD: the SECOND sparse 3D encoder (spconv), from voxels to a dense bird's-eye map.

Paper shapes (grid (nx, ny, nz) = (1408, 1600, 40), channels (16, 32, 64, 64)), written
``[D, H, W]`` = ``[z, y, x]`` as spconv orders them:

    input          [41, 1600, 1408] x 4     (sparse shape = grid + 1 in z, as in SECOND)
    2x SubM3d      [41, 1600, 1408] x 16
    SpConv3d s2    [21,  800,  704] x 32    + 2x SubM3d
    SpConv3d s2    [11,  400,  352] x 64    + 3x SubM3d
    SpConv3d s2    [ 5,  200,  176] x 64    (z padding 0) + 3x SubM3d
    SpConv3d (3,1,1) s(2,1,1)  [2, 200, 176] x 64
    dense -> (B, 64 * 2 = 128, 200, 176)

Every size above is computed from the grid by :func:`_conv_out` in ``__init__``; nothing is typed
by hand. BatchNorm eps 1e-3, momentum 0.01, ReLU, convolutions without bias (as in SECOND).
"""

from __future__ import annotations

from typing import Sequence

import torch
from torch import nn

from .spconv_compat import spconv

__all__ = ["SpMiddleFHD"]


def _conv_out(n: int, k: int, s: int, p: int) -> int:
    """Output length of a (sparse) convolution: floor((n + 2p - k) / s) + 1."""
    return (n + 2 * p - k) // s + 1


def _bn(c: int) -> nn.BatchNorm1d:
    return nn.BatchNorm1d(c, eps=1e-3, momentum=0.01)


class SpMiddleFHD(nn.Module):
    """Sparse middle encoder.

    Args:
        grid_size: voxel grid ``(nx, ny, nz)`` (ego x, y, z).
        in_channels: voxel feature size (4 = x, y, z, intensity).
        channels: ``(c0, c1, c2, c3)`` widths of the four stages (paper ``(16, 32, 64, 64)``).
    Attributes:
        sparse_shape: ``[nz + 1, ny, nx]``.
        out_channels: ``c3 * D_out`` (paper 128), channels of the BEV map.
        bev_shape: ``(H, W)`` = ``(ny_out, nx_out)`` of the BEV map (paper (200, 176)); 8x downsampled.
    """

    def __init__(self, grid_size: Sequence[int], in_channels: int = 4, channels: Sequence[int] = (16, 32, 64, 64)) -> None:
        super().__init__()
        nx, ny, nz = (int(g) for g in grid_size)
        c0, c1, c2, c3 = (int(c) for c in channels)
        self.sparse_shape = [nz + 1, ny, nx]
        d, h, w = self.sparse_shape
        SubM, SpConv = spconv.SubMConv3d, spconv.SparseConv3d

        def subm(ci: int, co: int, key: str) -> list[nn.Module]:
            return [SubM(ci, co, 3, padding=1, bias=False, indice_key=key), _bn(co), nn.ReLU()]

        def down(ci: int, co: int, k, s, p) -> list[nn.Module]:
            return [SpConv(ci, co, k, stride=s, padding=p, bias=False), _bn(co), nn.ReLU()]

        layers: list[nn.Module] = []
        layers += subm(in_channels, c0, "subm0") + subm(c0, c0, "subm0")  # [d, h, w] x c0
        layers += down(c0, c1, 3, 2, 1)
        d, h, w = _conv_out(d, 3, 2, 1), _conv_out(h, 3, 2, 1), _conv_out(w, 3, 2, 1)  # paper [21, 800, 704]
        layers += subm(c1, c1, "subm1") + subm(c1, c1, "subm1")
        layers += down(c1, c2, 3, 2, 1)
        d, h, w = _conv_out(d, 3, 2, 1), _conv_out(h, 3, 2, 1), _conv_out(w, 3, 2, 1)  # paper [11, 400, 352]
        layers += subm(c2, c2, "subm2") + subm(c2, c2, "subm2") + subm(c2, c2, "subm2")
        layers += down(c2, c3, 3, 2, [0, 1, 1])
        d, h, w = _conv_out(d, 3, 2, 0), _conv_out(h, 3, 2, 1), _conv_out(w, 3, 2, 1)  # paper [5, 200, 176]
        layers += subm(c3, c3, "subm3") + subm(c3, c3, "subm3") + subm(c3, c3, "subm3")
        layers += down(c3, c3, (3, 1, 1), (2, 1, 1), 0)
        d = _conv_out(d, 3, 2, 0)  # paper [2, 200, 176]
        if d < 1 or h < 1 or w < 1:
            raise ValueError(f"grid {tuple(grid_size)} too small for SpMiddleFHD (output [{d}, {h}, {w}])")
        self.net = spconv.SparseSequential(*layers)
        self.out_depth = d
        self.out_channels = c3 * d
        self.bev_shape = (h, w)

    def forward(self, voxel_features: torch.Tensor, voxel_coords: torch.Tensor, batch_size: int) -> torch.Tensor:
        """Voxel features (V, C_in) float and coords (V, 4) int32 ``(b, iz, iy, ix)`` -> BEV (B, C_out, H, W).

        With ``V = 0`` (every cloud empty) spconv is not called (it cannot build rule books for
        zero voxels); the map is all zeros, the same value spconv's ``dense()`` gives an empty sample, and the
        encoder's parameters get zero (not missing) gradients.
        """
        h, w = self.bev_shape
        if voxel_coords.shape[0] == 0:
            zeros = voxel_features.new_zeros((batch_size, self.out_channels, h, w))
            # keep every parameter in the graph (zero gradient) so that DDP does not see unused parameters
            return zeros + 0.0 * sum(p.sum() for p in self.parameters())
        x = spconv.SparseConvTensor(voxel_features, voxel_coords.int(), self.sparse_shape, batch_size)
        x = self.net(x).dense()  # (B, c3, D_out, H, W)
        return x.reshape(batch_size, -1, h, w)  # channels ordered (c, d), as in SECOND
