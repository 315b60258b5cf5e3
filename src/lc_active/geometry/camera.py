"""Pinhole camera model (camera frame: x right, y down, z forward; metres; pixels 0-based, centres at i + 0.5)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import torch

__all__ = ["PinholeCamera"]


@dataclass(frozen=True)
class PinholeCamera:
    """Undistorted pinhole camera.

    Args:
        width, height: image size in pixels.
        fx, fy: focal lengths in pixels.
        cx, cy: principal point in pixels, in the convention where pixel ``(i, j)`` covers
            ``[i, i+1) x [j, j+1)`` so its centre is ``(i + 0.5, j + 0.5)``.
    """

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float

    def __post_init__(self) -> None:
        if self.width <= 0 or self.height <= 0:
            raise ValueError(f"camera image size must be positive, got {self.width}x{self.height}")
        if self.fx <= 0 or self.fy <= 0:
            raise ValueError(f"focal lengths must be positive, got fx={self.fx}, fy={self.fy}")
        if not (0 < self.cx < self.width and 0 < self.cy < self.height):
            raise ValueError(
                f"principal point ({self.cx}, {self.cy}) lies outside the {self.width}x{self.height} image: "
                "intrinsics and image size do not fit together"
            )

    @classmethod
    def from_hfov(cls, width: int, height: int, hfov_deg: float) -> "PinholeCamera":
        """Square pixels, centred principal point, focal length from the horizontal field of view."""
        f = (width / 2) / math.tan(math.radians(hfov_deg) / 2)
        return cls(width, height, f, f, width / 2, height / 2)

    @classmethod
    def make(
        cls,
        width: int,
        height: int,
        hfov_deg: float | None = None,
        fx: float | None = None,
        fy: float | None = None,
        cx: float | None = None,
        cy: float | None = None,
    ) -> "PinholeCamera":
        """Config entry point: give either ``hfov_deg`` or ``fx`` (``fy`` defaults to ``fx``, the principal
        point to the image centre)."""
        if (hfov_deg is None) == (fx is None):
            raise ValueError("give exactly one of hfov_deg and fx for the camera")
        if hfov_deg is not None:
            fx = (width / 2) / math.tan(math.radians(hfov_deg) / 2)
        return cls(width, height, fx, fy if fy is not None else fx, cx if cx is not None else width / 2, cy if cy is not None else height / 2)

    def scaled(self, factor: float) -> "PinholeCamera":
        """The same camera at ``factor`` times the resolution (same field of view)."""
        w, h = max(1, round(self.width * factor)), max(1, round(self.height * factor))
        sx, sy = w / self.width, h / self.height
        return PinholeCamera(w, h, self.fx * sx, self.fy * sy, self.cx * sx, self.cy * sy)

    @property
    def hfov(self) -> float:
        """Horizontal field of view between the outer edges of the first and last columns (radians)."""
        return math.atan(self.cx / self.fx) + math.atan((self.width - self.cx) / self.fx)

    def check_image(self, height: int, width: int, what: str = "depth map") -> None:
        """Raise if an image of size (height, width) does not belong to this camera."""
        if (height, width) != (self.height, self.width):
            raise ValueError(
                f"{what} is {height}x{width} (HxW) but the camera's intrinsics are for "
                f"{self.height}x{self.width}; use the matching camera preset or resize the data"
            )

    def column_directions(self, device=None, dtype=torch.float32) -> torch.Tensor:
        """Unit xz-directions (W, 2) of the camera rays through each column's pixel centre, left to right."""
        u = torch.arange(self.width, device=device, dtype=torch.float64) + 0.5
        x = (u - self.cx) / self.fx
        d = torch.stack((x, torch.ones_like(x)), dim=-1)
        return (d / d.norm(dim=-1, keepdim=True)).to(dtype)

    def pixel_rays(self, device=None, dtype=torch.float32) -> torch.Tensor:
        """Rays (H, W, 3) through pixel centres, scaled so that z = 1 (multiply by planar depth to get points)."""
        v = torch.arange(self.height, device=device, dtype=dtype) + 0.5
        u = torch.arange(self.width, device=device, dtype=dtype) + 0.5
        vv, uu = torch.meshgrid(v, u, indexing="ij")
        return torch.stack(((uu - self.cx) / self.fx, (vv - self.cy) / self.fy, torch.ones_like(uu)), dim=-1)

    def backproject(self, depth: torch.Tensor) -> torch.Tensor:
        """Planar depth (..., H, W) in metres -> camera-frame points (..., H, W, 3)."""
        self.check_image(depth.shape[-2], depth.shape[-1])
        return self.pixel_rays(depth.device, depth.dtype) * depth.unsqueeze(-1)

    def project(self, points: torch.Tensor) -> torch.Tensor:
        """Camera-frame points (..., 3) -> pixel coordinates (..., 2) (u, v); undefined for z <= 0."""
        z = points[..., 2]
        return torch.stack((self.fx * points[..., 0] / z + self.cx, self.fy * points[..., 1] / z + self.cy), dim=-1)
