"""LiDAR simulators on dense depth maps (camera frame: x right, y down, z forward; metres).

A beam is a ray from the LiDAR origin ``(0, origin_y, 0)`` (on the camera's vertical axis;
``origin_y > 0`` is below the camera) with azimuth ``phi`` (about camera y, 0 = forward, positive to
the right) and elevation ``eps`` (positive = up). Every such ray has ``x / z = tan(phi)``, so it is
seen in exactly one image column. Its return is the **first surface along the ray** as sampled by the
depth map: walking up the column from the bottom of the image (near to far along the beam), the first
pixel whose surface depth is not beyond the depth at which the beam passes that pixel. For a LiDAR at
the camera centre (``origin_y = 0``) the whole beam projects to one pixel, whose depth is the return.

Presets (``original_system.md`` §3): the paper's single-beam LiDAR (0.3 m below the camera,
horizontal, 0.4 deg azimuth resolution, 80 m range) and an N-beam LiDAR at the camera centre
(vertical FOV 26.9 deg * N / 64, elevations evenly spaced, 0.08 deg azimuth resolution).
"""

from __future__ import annotations

import math

import torch

from lc_active.geometry.camera import PinholeCamera
from lc_active.sensors.curtain import validate_depth

__all__ = ["BeamLidar", "single_beam_lidar", "multi_beam_lidar"]


class BeamLidar:
    """A LiDAR with a fixed set of beams sweeping the camera's horizontal field of view.

    Args:
        elevations_deg: beam elevations (degrees, positive up).
        azimuth_resolution_deg: azimuth step (degrees); one beam per step across the camera FOV.
        origin_y_m: LiDAR height offset along camera y (metres, positive = below the camera).
        max_range_m: returns further than this from the LiDAR are dropped.
    """

    def __init__(
        self,
        elevations_deg: list[float],
        azimuth_resolution_deg: float,
        origin_y_m: float = 0.0,
        max_range_m: float = 80.0,
    ) -> None:
        if len(elevations_deg) == 0:
            raise ValueError("a LiDAR needs at least one beam elevation")
        if azimuth_resolution_deg <= 0:
            raise ValueError(f"azimuth_resolution_deg must be positive, got {azimuth_resolution_deg}")
        self.elevations_deg = [float(e) for e in elevations_deg]
        self.azimuth_resolution_deg = float(azimuth_resolution_deg)
        self.origin_y_m = float(origin_y_m)
        self.max_range_m = float(max_range_m)

    def azimuths(self, camera: PinholeCamera) -> torch.Tensor:
        """(A,) beam azimuths (radians): centres of the resolution sectors that fit in the camera FOV."""
        left = -math.atan(camera.cx / camera.fx)
        right = math.atan((camera.width - camera.cx) / camera.fx)
        step = math.radians(self.azimuth_resolution_deg)
        count = int(math.floor((right - left) / step + 1e-9))
        return left + step * (torch.arange(count, dtype=torch.float64) + 0.5)

    def __call__(self, depth: torch.Tensor, camera: PinholeCamera) -> torch.Tensor:
        """Simulate one sweep per depth map.

        Args:
            depth: (B, H, W) planar depth in metres (+inf / <= 0 / sky = no surface).
            camera: the camera of the depth maps.
        Returns:
            (P, 5) rows ``(batch_index, x, y, z, 1.0)``, camera frame, metres; the last column is the
            paper's intensity feature for LiDAR points.
        """
        depth = validate_depth(depth, camera)
        dev, dtype = depth.device, depth.dtype
        phi = self.azimuths(camera).to(dev)
        eps = torch.tensor([math.radians(e) for e in self.elevations_deg], device=dev, dtype=torch.float64)
        phi, eps = torch.meshgrid(phi, eps, indexing="ij")
        phi, eps = phi.reshape(-1), eps.reshape(-1)  # (R,) one entry per beam
        tan_phi = torch.tan(phi)
        slope_y = -torch.tan(eps) / torch.cos(phi)  # beam's dy/dz
        column = torch.floor(camera.fx * tan_phi + camera.cx).long().clamp(0, camera.width - 1)
        # image row of the beam at depth z: v(z) = c_beam + fy * origin_y / z
        c_beam = camera.cy + camera.fy * slope_y
        if self.origin_y_m == 0.0:
            z, valid = self._centre_returns(depth, camera, column, c_beam)
        else:
            z, valid = self._offset_returns(depth, camera, column, c_beam)
        direction = torch.stack((tan_phi, slope_y, torch.ones_like(phi)), dim=-1).to(dtype)  # (R, 3), z = 1
        origin = torch.tensor([0.0, self.origin_y_m, 0.0], device=dev, dtype=dtype)
        xyz = origin + direction.unsqueeze(0) * z.unsqueeze(-1)  # (B, R, 3)
        valid &= (xyz - origin).norm(dim=-1) <= self.max_range_m
        b, r = valid.nonzero(as_tuple=True)
        ones = torch.ones_like(b, dtype=dtype).unsqueeze(-1)
        return torch.cat((b.to(dtype).unsqueeze(-1), xyz[b, r], ones), dim=-1)

    @staticmethod
    def _centre_returns(depth, camera, column, c_beam):
        """Beams from the camera centre: each is one pixel; returns (z (B, R), valid (B, R))."""
        row = torch.floor(c_beam).long()
        inside = (row >= 0) & (row < camera.height)
        z = depth[:, row.clamp(0, camera.height - 1), column]
        return z, inside.unsqueeze(0) & torch.isfinite(z)

    def _offset_returns(self, depth, camera, column, c_beam):
        """Beams from below/above the camera: walk each beam's column from near to far."""
        h = self.origin_y_m
        rows = torch.arange(camera.height, device=depth.device, dtype=torch.float64).unsqueeze(0)  # (1, H)
        # the beam crosses image row v (its top edge v, bottom edge v+1) for depths between these
        a, b = rows - c_beam.unsqueeze(1), rows + 1 - c_beam.unsqueeze(1)  # (R, H)
        z_edge_top = torch.where(a * h > 0, camera.fy * h / a, torch.full_like(a, math.inf))
        z_edge_bottom = torch.where(b * h > 0, camera.fy * h / b, torch.full_like(b, math.inf))
        z_enter = torch.minimum(z_edge_top, z_edge_bottom)
        z_leave = torch.maximum(z_edge_top, z_edge_bottom)
        crosses = (a * h > 0) | (b * h > 0)  # the beam passes this row at positive depth
        surface = depth[:, :, column].transpose(1, 2).double()  # (B, R, H) depth along each beam's column
        hit = crosses & (surface <= z_leave)
        # "first" = nearest along the beam = smallest z_enter among hits
        key = torch.where(hit, z_enter.expand_as(hit), torch.full_like(surface, math.inf))
        nearest, row = key.min(dim=-1)
        valid = torch.isfinite(nearest)
        z_surface = surface.gather(-1, row.unsqueeze(-1)).squeeze(-1)
        lo = z_enter.expand_as(surface).gather(-1, row.unsqueeze(-1)).squeeze(-1)
        hi = z_leave.expand_as(surface).gather(-1, row.unsqueeze(-1)).squeeze(-1)
        # within one pixel the surface depth is only known to the pixel: keep it on the beam's segment
        z = torch.minimum(torch.maximum(z_surface, lo), hi)
        return z.to(depth.dtype), valid


def single_beam_lidar(
    origin_y_m: float = 0.3, azimuth_resolution_deg: float = 0.4, max_range_m: float = 80.0
) -> BeamLidar:
    """The paper's single-beam LiDAR: one horizontal beam 0.3 m below the camera, 0.4 deg, 80 m."""
    return BeamLidar([0.0], azimuth_resolution_deg, origin_y_m, max_range_m)


def multi_beam_lidar(
    num_beams: int, azimuth_resolution_deg: float = 0.08, max_range_m: float = 80.0, origin_y_m: float = 0.0
) -> BeamLidar:
    """N-beam LiDAR at the camera centre with vertical FOV 26.9 deg * N / 64 (N = 64: +-13.45 deg)."""
    if num_beams < 1:
        raise ValueError(f"num_beams must be >= 1, got {num_beams}")
    half = 26.9 * num_beams / 64 / 2
    if num_beams == 1:
        elevations = [0.0]
    else:
        elevations = [-half + 2 * half * i / (num_beams - 1) for i in range(num_beams)]
    return BeamLidar(elevations, azimuth_resolution_deg, origin_y_m, max_range_m)
