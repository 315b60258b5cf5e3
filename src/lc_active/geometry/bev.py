"""Regular bird's-eye grids on the camera xz-plane (the frame the planner works in)."""

from __future__ import annotations

from dataclasses import dataclass

import torch

__all__ = ["BevGrid"]


@dataclass(frozen=True)
class BevGrid:
    """A regular grid on the camera xz-plane (x right, z forward, metres).

    Cell ``(i, j)`` has its centre at ``(x0 + i * dx, z0 + j * dz)``; a map on this grid is a tensor
    ``(B, nx, nz)`` (axis 1 = increasing camera x, axis 2 = increasing depth z).
    """

    x0: float
    z0: float
    dx: float
    dz: float
    nx: int
    nz: int

    def centres(self, device=None, dtype=torch.float32) -> tuple[torch.Tensor, torch.Tensor]:
        """Cell-centre coordinates: x (nx,), z (nz,) in metres."""
        x = self.x0 + self.dx * torch.arange(self.nx, device=device, dtype=dtype)
        z = self.z0 + self.dz * torch.arange(self.nz, device=device, dtype=dtype)
        return x, z

    def extent(self) -> tuple[float, float, float, float]:
        """(x_min, x_max, z_min, z_max) of the cells' outer edges, for plotting."""
        return (
            self.x0 - self.dx / 2,
            self.x0 + self.dx * (self.nx - 0.5),
            self.z0 - self.dz / 2,
            self.z0 + self.dz * (self.nz - 0.5),
        )
