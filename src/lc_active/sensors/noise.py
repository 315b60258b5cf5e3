"""Noise model for light-curtain returns.

The authors' code has no noise model (``original_system.md`` §4.4), so the paper's "10 % noise"
experiment cannot be reproduced from it. **This definition is ours.** Noise at level ``p`` means:

* **dropout** - each true return is lost independently with probability ``p`` (missed triggers);
* **spurious returns** - ``round(p * n_true)`` false returns per curtain (ambient light, sensor noise),
  each at a uniformly random pixel of an illuminated column, within the curtain's vertical extent and
  height limit, placed on the curtain (as a device would report it) with intensity ~ U[threshold, 1];
* **range jitter** - every surviving true return moves along its pixel ray by Gaussian noise with
  standard deviation ``p`` times the local sheet thickness (the device cannot localise a surface
  inside the sheet better than its thickness).

``CurtainNoise.preset("paper10")`` is ``p = 0.1`` for all three.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import torch

from lc_active.sensors.curtain import CurtainReturns, CurtainSimulator

__all__ = ["CurtainNoise"]


@dataclass(frozen=True)
class CurtainNoise:
    """Dropout, spurious returns and range jitter (see module docstring).

    Args:
        dropout: probability that a true return is lost.
        spurious_fraction: number of false returns per curtain, as a fraction of its true returns.
        jitter_fraction: std of the range jitter, as a fraction of the local sheet thickness.
    """

    dropout: float = 0.0
    spurious_fraction: float = 0.0
    jitter_fraction: float = 0.0

    def __post_init__(self) -> None:
        if not 0 <= self.dropout <= 1:
            raise ValueError(f"dropout must be in [0, 1], got {self.dropout}")
        if self.spurious_fraction < 0 or self.jitter_fraction < 0:
            raise ValueError("spurious_fraction and jitter_fraction must be non-negative")

    @classmethod
    def preset(cls, name: str) -> "CurtainNoise":
        """``"none"`` or ``"paper10"`` (our definition of the paper's 10 % noise)."""
        presets = {"none": cls(), "paper10": cls(0.1, 0.1, 0.1)}
        if name not in presets:
            raise ValueError(f"unknown noise preset {name!r}; choose one of {sorted(presets)}")
        return presets[name]

    @property
    def is_zero(self) -> bool:
        return self.dropout == 0 and self.spurious_fraction == 0 and self.jitter_fraction == 0

    def __call__(
        self, returns: CurtainReturns, simulator: CurtainSimulator, generator: torch.Generator | None = None
    ) -> CurtainReturns:
        """Apply the noise to ``returns`` produced by ``simulator`` (random draws from ``generator``)."""
        if self.is_zero:
            return returns
        points, thickness, pixels = returns.points, returns.thickness, returns.pixels
        dev, dtype = points.device, points.dtype

        gen_device = generator.device if generator is not None else "cpu"

        def rand(*shape):
            return torch.rand(shape, generator=generator, device=gen_device).to(dev, dtype)

        def randn(*shape):
            return torch.randn(shape, generator=generator, device=gen_device).to(dev, dtype)

        n = points.shape[0]
        keep = rand(n) >= self.dropout
        points, thickness, pixels = points[keep].clone(), thickness[keep], pixels[keep]
        if self.jitter_fraction > 0 and points.shape[0] > 0:
            xyz = points[:, 1:4]
            rng = xyz.norm(dim=-1, keepdim=True)
            shift = randn(points.shape[0], 1) * self.jitter_fraction * thickness.unsqueeze(-1)
            points[:, 1:4] = xyz * (1 + shift / rng)
        fake = self._spurious(returns, simulator, rand)
        batch_order = torch.cat((points[:, 0], fake.points[:, 0])).argsort(stable=True)
        return replace(
            returns,
            points=torch.cat((points, fake.points))[batch_order],
            thickness=torch.cat((thickness, fake.thickness))[batch_order],
            pixels=torch.cat((pixels, fake.pixels))[batch_order],
        )

    def _spurious(self, returns: CurtainReturns, simulator: CurtainSimulator, rand) -> CurtainReturns:
        """False returns on illuminated columns (see module docstring); only the point fields are set."""
        dev = simulator.device
        cam = dev.camera
        B = returns.illuminated.shape[0]
        counts = torch.bincount(returns.points[:, 0].long(), minlength=B)
        n_fake = torch.round(counts.to(torch.float64) * self.spurious_fraction).long()
        n_fake = torch.where(returns.illuminated.any(-1), n_fake, torch.zeros_like(n_fake))
        total = int(n_fake.sum())
        dtype, device = returns.points.dtype, returns.points.device
        if total == 0:
            empty = returns.points.new_zeros((0, 5))
            return replace(returns, points=empty, thickness=empty[:, 0], pixels=empty[:, :2].long())
        b = torch.repeat_interleave(torch.arange(B, device=device), n_fake.to(device))
        # a uniformly random illuminated column of each curtain
        lit = returns.illuminated[b].to(dtype)
        u = _sample_columns(lit, rand)
        executed = returns.executed_profile[b, u]  # (F, 2)
        zc = executed[:, 1]
        slope_lo, slope_hi = simulator.slope_bounds(zc)
        row_lo = (slope_lo * cam.fy + cam.cy - 0.5).ceil().clamp(0, cam.height - 1)
        row_hi = (slope_hi * cam.fy + cam.cy - 0.5).floor().clamp(0, cam.height - 1)
        v = (row_lo + rand(total) * (row_hi - row_lo + 1)).floor().clamp(max=cam.height - 1).long()
        ray_x = (u.to(dtype) + 0.5 - cam.cx) / cam.fx
        ray_y = (v.to(dtype) + 0.5 - cam.cy) / cam.fy
        intensity = simulator.intensity_threshold + rand(total) * (1 - simulator.intensity_threshold)
        points = torch.stack((b.to(dtype), ray_x * zc, ray_y * zc, zc, intensity), dim=-1)
        z_near, z_far = dev.sheet_depth_bounds(executed)
        thickness = (z_far - z_near) * torch.sqrt(ray_x**2 + ray_y**2 + 1)
        return replace(returns, points=points, thickness=thickness, pixels=torch.stack((v, u), dim=-1))


def _sample_columns(weights: torch.Tensor, rand) -> torch.Tensor:
    """One column index per row of ``weights`` (F, T), uniform over the non-zero entries."""
    cdf = weights.cumsum(-1)
    target = rand(weights.shape[0]) * cdf[:, -1]
    return torch.searchsorted(cdf, target.unsqueeze(-1), right=True).squeeze(-1).clamp(max=weights.shape[1] - 1)
