"""The scene record every dataset yields, and its batch.

A :class:`Scene` is one camera frame: a dense planar depth map, the camera that took it and the
ground-truth objects. Boxes are in the ego frame (x forward, y left, z up, origin at the camera,
see :mod:`lc_active.geometry.frames`) as ``(x, y, z, l, w, h, yaw)`` with the geometric centre;
the KITTI fields the evaluation needs (2D box, truncation, occlusion, alpha) travel alongside, with
the image scale of the frame relative to its dataset's native resolution, so the evaluation can judge
KITTI's difficulty heights (40 / 25 / 25 px, defined on 1242x375 images) in native pixels.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, replace

import torch

from lc_active.geometry.camera import PinholeCamera

__all__ = ["Scene", "SceneBatch", "collate_scenes", "KITTI_CLASSES"]

#: Class names accepted by the readers (the KITTI object classes; VKITTI uses Car, Van, DontCare).
KITTI_CLASSES = frozenset(
    {"Car", "Van", "Truck", "Pedestrian", "Person_sitting", "Cyclist", "Tram", "Misc", "DontCare"}
)


@dataclass
class Scene:
    """One frame.

    Attributes:
        depth: (H, W) float32 planar z-depth in metres, camera frame; ``+inf`` where no surface (sky).
        camera: the pinhole camera; ``camera.check_image(H, W)`` holds.
        boxes: (M, 7) float32 ego boxes ``(x, y, z, l, w, h, yaw)``, metres / radians, geometric centre.
        names: M class names (``"Car"``, ``"Van"``, ``"Pedestrian"``, ``"DontCare"``, ...).
        bbox2d: (M, 4) float32 image boxes ``(left, top, right, bottom)`` in pixels (inclusive pixel indices).
        truncated: (M,) float32 truncation ratio in [0, 1] (0 = fully inside the image).
        occluded: (M,) int64 occlusion level (0 visible, 1 partly, 2 largely occluded, 3 unknown).
        alpha: (M,) float32 KITTI observation angle in radians, [-pi, pi).
        frame_id: a unique frame name, e.g. ``"0001/clone/00042"``.
        image_scale: resolution of ``depth``, ``camera`` and ``bbox2d`` relative to the dataset's native
            resolution (1.0 for real Virtual KITTI 1242x375 and SYNTHIA-AL 640x480; 0.5 for the synthetic
            default, rendered at 621x188 with VKITTI's intrinsics halved). The evaluation divides 2D boxes
            by it, so difficulty thresholds are applied in native pixels.
        ground: ``None`` or (4,) float32 the ground plane under the vehicle in the camera frame, ``(n, d)`` with
            the unit normal ``n`` pointing up: a camera-frame point ``p`` is ``n . p + d`` metres above it (from
            the frame's extrinsics: the vehicle's attitude, as an IMU measures it, and the camera's height).
    """

    depth: torch.Tensor
    camera: PinholeCamera
    boxes: torch.Tensor
    names: list[str]
    bbox2d: torch.Tensor
    truncated: torch.Tensor
    occluded: torch.Tensor
    alpha: torch.Tensor
    frame_id: str
    image_scale: float = 1.0
    ground: torch.Tensor | None = None

    def __post_init__(self) -> None:
        scale = self.image_scale
        if isinstance(scale, bool) or not isinstance(scale, numbers.Real) or not 0 < float(scale) < math.inf:
            raise ValueError(f"frame {self.frame_id}: image_scale must be a positive number, got {scale!r}")
        self.image_scale = float(scale)
        self.camera.check_image(self.depth.shape[-2], self.depth.shape[-1], what=f"depth map of frame {self.frame_id}")
        m = len(self.names)
        for field, t, tail in (
            ("boxes", self.boxes, (7,)),
            ("bbox2d", self.bbox2d, (4,)),
            ("truncated", self.truncated, ()),
            ("occluded", self.occluded, ()),
            ("alpha", self.alpha, ()),
        ):
            if tuple(t.shape) != (m, *tail):
                raise ValueError(
                    f"frame {self.frame_id}: {field} has shape {tuple(t.shape)}, expected {(m, *tail)} for {m} objects"
                )
        if self.ground is not None and tuple(self.ground.shape) != (4,):
            raise ValueError(f"frame {self.frame_id}: ground has shape {tuple(self.ground.shape)}, expected (4,)")

    def to(self, device: torch.device | str) -> "Scene":
        """A copy with all tensors on ``device``."""
        return replace(
            self,
            depth=self.depth.to(device),
            boxes=self.boxes.to(device),
            bbox2d=self.bbox2d.to(device),
            truncated=self.truncated.to(device),
            occluded=self.occluded.to(device),
            alpha=self.alpha.to(device),
            ground=None if self.ground is None else self.ground.to(device),
        )


@dataclass
class SceneBatch:
    """B scenes taken with one shared camera.

    Attributes:
        depth: (B, H, W) float32 planar depth in metres (``+inf`` = no surface).
        camera: the camera shared by all samples.
        boxes, bbox2d, truncated, occluded, alpha: per-sample lists of the :class:`Scene` tensors.
        names: per-sample lists of class names.
        frame_ids: B frame names.
        image_scale: the scenes' common :attr:`Scene.image_scale` (resolution relative to native).
        ground: (B, 4) the scenes' :attr:`Scene.ground` planes (camera frame), or ``None`` if any scene has none.
    """

    depth: torch.Tensor
    camera: PinholeCamera
    boxes: list[torch.Tensor]
    names: list[list[str]]
    bbox2d: list[torch.Tensor]
    truncated: list[torch.Tensor]
    occluded: list[torch.Tensor]
    alpha: list[torch.Tensor]
    frame_ids: list[str]
    image_scale: float = 1.0
    ground: torch.Tensor | None = None

    def __len__(self) -> int:
        return self.depth.shape[0]

    def to(self, device: torch.device | str) -> "SceneBatch":
        """A copy with all tensors on ``device``."""
        return replace(
            self,
            depth=self.depth.to(device),
            boxes=[t.to(device) for t in self.boxes],
            bbox2d=[t.to(device) for t in self.bbox2d],
            truncated=[t.to(device) for t in self.truncated],
            occluded=[t.to(device) for t in self.occluded],
            alpha=[t.to(device) for t in self.alpha],
            ground=None if self.ground is None else self.ground.to(device),
        )

    def pin_memory(self) -> "SceneBatch":
        """A copy in pinned memory (called by ``DataLoader(pin_memory=True)``)."""
        return replace(
            self,
            depth=self.depth.pin_memory(),
            boxes=[t.pin_memory() for t in self.boxes],
            bbox2d=[t.pin_memory() for t in self.bbox2d],
            truncated=[t.pin_memory() for t in self.truncated],
            occluded=[t.pin_memory() for t in self.occluded],
            alpha=[t.pin_memory() for t in self.alpha],
            ground=None if self.ground is None else self.ground.pin_memory(),
        )


def collate_scenes(scenes: list[Scene]) -> SceneBatch:
    """Stack B scenes into a :class:`SceneBatch`; raises ``ValueError`` if their cameras or image scales differ."""
    if not scenes:
        raise ValueError("collate_scenes needs at least one scene")
    camera = scenes[0].camera
    for s in scenes[1:]:
        if s.camera != camera:
            raise ValueError(
                f"cannot batch frames with different cameras: {scenes[0].frame_id} has {camera}, "
                f"{s.frame_id} has {s.camera}; use batch_size=1 or one camera per dataset"
            )
        if s.image_scale != scenes[0].image_scale:
            raise ValueError(
                f"cannot batch frames with different image scales: {scenes[0].frame_id} has "
                f"{scenes[0].image_scale}, {s.frame_id} has {s.image_scale}"
            )
    return SceneBatch(
        depth=torch.stack([s.depth for s in scenes]),
        camera=camera,
        boxes=[s.boxes for s in scenes],
        names=[list(s.names) for s in scenes],
        bbox2d=[s.bbox2d for s in scenes],
        truncated=[s.truncated for s in scenes],
        occluded=[s.occluded for s in scenes],
        alpha=[s.alpha for s in scenes],
        frame_ids=[s.frame_id for s in scenes],
        image_scale=float(scenes[0].image_scale),
        ground=torch.stack([s.ground for s in scenes]) if all(s.ground is not None for s in scenes) else None,
    )
