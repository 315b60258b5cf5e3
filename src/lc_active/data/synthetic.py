"""Procedural driving scenes with dense depth and 3D boxes, written in the Virtual KITTI 1.3.1 layout.

A frame is a straight street seen from a car's camera 1.65 m above the road: parked and moving cars
(body + cabin + wheels), vans and trucks, pedestrians, poles, trees, walls and buildings. Depth is
ray-cast in batched torch: the image is cut into tiles, every primitive (oriented box or cylinder) is
culled to the tiles its projection overlaps, and ray-box / ray-cylinder intersections are evaluated
for all (pixel, primitive) pairs of a group of tiles at once. The road has relief (grades, vertical curves,
crown or superelevation: :mod:`lc_active.data.relief`, intersected exactly), vehicles, walls and medians
rest on it following its slope, other objects stand upright on it, and the ego body pitches and rolls on it
with the camera and every sensor rigid with the body, so depth maps are in the tilted camera frame.
Labels (2D box, truncation ratio, occupancy ratio, occlusion level) come from the rendered
per-pixel instance visibility, so the files can be read back by
:class:`lc_active.data.vkitti.VKittiDataset` like real Virtual KITTI.

Objects are placed in the level frame of :mod:`lc_active.data.relief` (x along the ego heading on the
horizontal, y left, z up against gravity, origin on the road under the camera) and ray cast in the camera
frame (x right, y down, z forward).

Labels keep KITTI's convention (camera-frame boxes with ``rotation_y`` only): a vehicle tilted by the road
or seen from a tilted camera keeps its own dimensions and its geometric centre, its ``rotation_y`` is the
heading's direction in the camera's x-z plane, and the residual tilt (a few degrees) goes to the ``rx`` /
``rz`` columns, which the readers ignore, as KITTI's annotators fit upright boxes.

Command line::

    python -m lc_active.data.synthetic --out DIR --frames N --seed S [--scale 0.5] [--world synth]
    python -m lc_active.data.synthetic --from-manifest DIR/manifest_<world>.json   # regenerate a split exactly

The manifest of a split records the SHA-256 of every file the reader reads (``files``), so the dataset check
on start (:mod:`lc_active.data.check`) finds a truncated or changed file before training and can say which
command regenerates it.
"""

from __future__ import annotations

import argparse
import json
import math
import shutil
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path

import numpy as np
import torch
from PIL import Image
from tqdm import tqdm

from lc_active.data.check import sha256_file
from lc_active.data.relief import Rig, RoadSurface, sample_cross_section, sample_profile, sample_rig, surface_frame
from lc_active.data.vkitti import EXTRINSICS_COLUMNS, MOT_COLUMNS, VKITTI_CAMERA, extrinsics_path, occlusion_level, write_depth_png_cm
from lc_active.errors import ConfigurationError, CorruptDataError
from lc_active.geometry.camera import PinholeCamera
from lc_active.geometry.frames import cam_to_ego, ego_to_cam, ego_to_kitti_boxes, wrap_angle

__all__ = [
    "GeneratorConfig",
    "SyntheticFrame",
    "Primitives",
    "generate_frame",
    "raycast",
    "ground_depth",
    "generate_dataset",
    "ensure_synthetic_dataset",
    "world_generator",
    "regenerate_from_manifest",
    "dataset_statistics",
    "format_statistics",
    "main",
]

#: Depth beyond the VKITTI far plane (655.35 m, the largest 16-bit cm value) counts as no surface.
FAR_PLANE = 655.34
_NEAR = 0.05  # metres; primitives entirely closer than this (in camera z) are culled
_COLORS = ("Black", "White", "Red", "Blue", "Silver", "Grey", "Green", "Yellow")


@dataclass
class GeneratorConfig:
    """Distribution knobs of the scene generator (lengths in metres, angles in degrees as named).

    Pairs ``(lo, hi)`` are uniform ranges; integer pairs are inclusive count ranges.
    """

    scale: float = 0.5  # image scale relative to VKITTI's 1242x375
    camera_height: float = 1.65
    street_angle_deg: float = 8.0  # street direction relative to the camera: the half range or scale of the law
    # "uniform": U(±street_angle_deg); "laplace": Laplace(0, street_angle_deg) clipped to ±45°, heavy-tailed as the
    # headings of KITTI's aligned cars are (docs/streets.md, "Headings")
    street_angle_law: str = "uniform"
    road_half_width: tuple[float, float] = (3.5, 6.5)
    sidewalk_width: tuple[float, float] = (2.0, 4.0)
    max_forward: float = 70.0  # objects are placed up to this far along the street (the detector's range)
    parked_per_side: tuple[int, int] = (2, 6)
    parked_gap: tuple[float, float] = (0.8, 9.0)
    moving_cars: tuple[int, int] = (1, 5)
    crossing_prob: float = 0.35  # chance of one car crossing the street (not through a median)
    angled_parking_prob: float = 0.0  # per parked vehicle: angled / perpendicular bay or driveway (any heading)
    median_prob: float = 0.0  # chance that a hedge / fence median separates the two directions
    median_height: tuple[float, float] = (1.4, 1.6)  # above the single beam (1.35 m), below the camera (1.65 m)
    parked_heading_jitter_deg: float = 12.0
    moving_heading_jitter_deg: float = 6.0
    van_fraction: float = 0.12
    truck_fraction: float = 0.05
    car_length: tuple[float, float] = (3.6, 4.9)
    car_width: tuple[float, float] = (1.6, 1.95)
    car_height: tuple[float, float] = (1.38, 1.75)
    van_length: tuple[float, float] = (4.4, 5.6)
    van_width: tuple[float, float] = (1.8, 2.1)
    van_height: tuple[float, float] = (1.9, 2.5)
    truck_length: tuple[float, float] = (6.0, 9.0)
    truck_width: tuple[float, float] = (2.3, 2.6)
    truck_height: tuple[float, float] = (2.8, 3.6)
    pedestrians: tuple[int, int] = (0, 6)  # per street that has any (see pedestrian_prob)
    pedestrian_prob: float = 1.0  # chance that a street has pedestrians at all (1: every street draws a count)
    poles: tuple[int, int] = (2, 8)
    trees: tuple[int, int] = (0, 8)
    building_prob: float = 0.7  # per street-side segment: building, else wall (wall_prob), else open
    wall_prob: float = 0.4
    occlusion_thresholds: tuple[float, float] = (0.8, 0.4)  # occupancy ratio -> occlusion level 0 / 1 / 2
    truncation_thresholds: tuple[float, float] = (0.15, 0.5)  # truncation ratio -> truncated flag 0 / 1 / 2
    dontcare_min_pixels: int = 20  # objects with fewer visible pixels are labelled DontCare
    dontcare_max_truncation: float = 0.75  # ... and so are objects truncated more than this
    # Road relief (lc_active.data.relief; every number's source: docs/streets.md). Zero = flat ground.
    grade_std_pct: float = 0.0  # stationary std of the longitudinal grade (%)
    grade_max_pct: float = 8.0  # grades are clipped to +-this
    grade_correlation: float = 0.0  # correlation of consecutive grades (AR(1) across a grade change)
    grade_length_m: tuple[float, float] = (50.0, 150.0)  # distance between grade changes
    vertical_curve_radius_m: tuple[float, float] = (1000.0, 5000.0)  # crest / sag curves joining the grades
    cross_slope_pct: tuple[float, float] = (0.0, 0.0)  # crown: each half of the road falls away from the centre
    superelevation_prob: float = 0.0  # chance that the road is banked one way instead (as in a curve)
    superelevation_pct: tuple[float, float] = (2.0, 6.0)
    # The ego body's pose relative to the road under it (camera, LiDARs and curtain device are rigid with it)
    pitch_offset_deg: float = 0.0  # nose up positive
    pitch_std_deg: float = 0.0
    pitch_per_g_deg: float = 0.0  # braking (negative acceleration) pitches the nose down by this per g
    accel_std_g: float = 0.0  # longitudinal acceleration std (g)
    roll_offset_deg: float = 0.0  # right side down positive
    roll_std_deg: float = 0.0

    def __post_init__(self) -> None:
        for f in fields(self):  # lists from a config file -> tuples, so the manifest compares equal
            v = getattr(self, f.name)
            if not isinstance(v, (int, float, str, bool)):
                setattr(self, f.name, tuple(v))

    def camera(self) -> PinholeCamera:
        """The VKITTI camera at ``scale``."""
        return VKITTI_CAMERA if self.scale == 1.0 else VKITTI_CAMERA.scaled(self.scale)


@dataclass
class Primitives:
    """Solid primitives in the camera frame, each owned by an object (index into the frame's objects).

    Attributes:
        box_centre: (N, 3) box centres, metres.
        box_axes: (N, 3, 3) rows = the box's unit axes in camera coordinates (camera -> local rotation).
        box_half: (N, 3) half extents along those axes.
        box_owner: (N,) int64 owning object.
        cyl_centre: (K, 3) cylinder centres; cyl_axis: (K, 3) unit axes; cyl_radius, cyl_half: (K,) radius and
            half length; cyl_owner: (K,) int64.
    """

    box_centre: torch.Tensor
    box_axes: torch.Tensor
    box_half: torch.Tensor
    box_owner: torch.Tensor
    cyl_centre: torch.Tensor
    cyl_axis: torch.Tensor
    cyl_radius: torch.Tensor
    cyl_half: torch.Tensor
    cyl_owner: torch.Tensor


@dataclass
class _Object:
    """One placed object: ego-frame footprint, class and parts in object-local coordinates.

    Local coordinates: a along the heading, b to the left, c up from the ground. Box parts are
    ``(a, b, c, half_a, half_b, half_c)``; cylinder parts ``(a, b, c, radius, half_length, axis)`` with
    axis ``"up"`` or ``"side"`` (along b).
    """

    name: str | None  # "Car", "Van", "Truck" or "Pedestrian" (labelled), None for stuff (buildings, poles, ...)
    x: float
    y: float
    yaw: float
    l: float
    w: float
    h: float
    model: str
    moving: bool = False
    boxes: list[tuple] = field(default_factory=list)
    cylinders: list[tuple] = field(default_factory=list)


@dataclass
class SyntheticFrame:
    """A rendered frame and its labels.

    Attributes:
        depth: (H, W) float32 planar depth in metres, ``+inf`` = sky.
        instance: (H, W) int64 index of the labelled object seen at each pixel, -1 for ground, sky and stuff.
        ground: (H, W) bool, pixels where the ground plane is the first surface.
        camera: the camera.
        labels: one dict per labelled object with the VKITTI MOT columns (see :data:`MOT_COLUMNS`).
        self_pixels: (M,) int64 pixels each labelled object covers when nothing else is drawn.
        rgb: (H, W, 3) uint8 a shaded class-colour image.
        world_to_camera: (4, 4) float64 the camera's pose (:func:`world_to_camera`), as Virtual KITTI's extrinsics.
    """

    depth: torch.Tensor
    instance: torch.Tensor
    ground: torch.Tensor
    camera: PinholeCamera
    labels: list[dict]
    self_pixels: torch.Tensor
    rgb: np.ndarray
    world_to_camera: torch.Tensor


# ----------------------------------------------------------------------------------------------- layout


def _car(rng, kind: str, cfg: GeneratorConfig, x: float, y: float, yaw: float, moving: bool) -> _Object:
    """A vehicle built from parts; every part lies inside the (l, w, h) label box."""
    u = rng.uniform
    if kind == "Car":
        l, w, h = u(*cfg.car_length), u(*cfg.car_width), u(*cfg.car_height)
        rw = u(0.29, 0.34)
        z1 = h * u(0.5, 0.6)  # top of the body, bottom of the cabin
        cab_l, cab_off = l * u(0.45, 0.6), -l * u(0.0, 0.1)
        boxes = [(0.0, 0.0, (0.22 + z1) / 2, l / 2, w / 2, (z1 - 0.22) / 2),
                 (cab_off, 0.0, (z1 + h) / 2, cab_l / 2, w * 0.44, (h - z1) / 2)]  # fmt: skip
        model = rng.choice(["Sedan4Door", "Hatchback", "SUV", "Sedan2Door"])
    elif kind == "Van":
        l, w, h = u(*cfg.van_length), u(*cfg.van_width), u(*cfg.van_height)
        rw = u(0.33, 0.38)
        z1 = h * u(0.45, 0.55)
        up_l = l * u(0.75, 0.85)
        boxes = [(0.0, 0.0, (0.28 + z1) / 2, l / 2, w / 2, (z1 - 0.28) / 2),
                 (-(l - up_l) / 2, 0.0, (z1 + h) / 2, up_l / 2, w * 0.48, (h - z1) / 2)]  # fmt: skip
        model = "Van"
    else:  # Truck: cab at the front, cargo box behind, chassis between the wheels
        l, w, h = u(*cfg.truck_length), u(*cfg.truck_width), u(*cfg.truck_height)
        rw = u(0.45, 0.52)
        cab_l, cab_h = 2.1, h * u(0.75, 0.88)
        cargo_l = l - cab_l - 0.2
        boxes = [(l / 2 - cab_l / 2, 0.0, (0.5 + cab_h) / 2, cab_l / 2, w * 0.47, (cab_h - 0.5) / 2),
                 (-l / 2 + cargo_l / 2, 0.0, (0.9 + h) / 2, cargo_l / 2, w / 2, (h - 0.9) / 2),
                 (0.0, 0.0, 0.7, l * 0.48, w * 0.35, 0.2)]  # fmt: skip
        model = "Truck"
    axle = l / 2 - 1.1 * rw - 0.2
    cylinders = [(sa * axle, sb * (w / 2 - 0.12), rw, rw, 0.11, "side") for sa in (-1, 1) for sb in (-1, 1)]
    return _Object(kind, x, y, yaw, l, w, h, str(model), moving, boxes, cylinders)


def _pedestrian(rng, x: float, y: float, yaw: float, moving: bool) -> _Object:
    h = rng.uniform(1.55, 1.9)
    leg = 0.48 * h
    cyl = [(0.0, 0.1, leg / 2, 0.08, leg / 2, "up"), (0.0, -0.1, leg / 2, 0.08, leg / 2, "up"),
           (0.0, 0.0, leg + 0.17 * h, 0.2, 0.17 * h, "up"),
           (0.0, 0.0, leg + 0.34 * h + (0.18 * h) / 2, 0.1, 0.09 * h, "up")]  # fmt: skip
    return _Object("Pedestrian", x, y, yaw, 0.6, 0.6, h, "Pedestrian", moving, [], cyl)


@dataclass
class _Street:
    """Where the street lies in the level frame: its angle ``phi`` (radians), road half width ``wr`` and the
    ego car's lateral position ``l_ego`` from the centre line (metres, left positive)."""

    phi: float
    wr: float
    l_ego: float


def _street_angle_deg(rng, cfg: GeneratorConfig) -> float:
    """One frame's street direction relative to the ego's axis (degrees), drawn by ``cfg.street_angle_law``."""
    if cfg.street_angle_law == "uniform":
        return float(rng.uniform(-cfg.street_angle_deg, cfg.street_angle_deg))
    if cfg.street_angle_law == "laplace":
        return float(np.clip(rng.laplace(0.0, cfg.street_angle_deg), -45.0, 45.0))
    raise ConfigurationError(f"street_angle_law={cfg.street_angle_law!r} is not a law; use 'uniform' or 'laplace'")


def _layout(rng, cfg: GeneratorConfig) -> tuple[list[_Object], _Street]:
    """Place the objects of one street by their level-frame footprint (Python loop over objects only)."""
    u = rng.uniform
    phi = math.radians(_street_angle_deg(rng, cfg))
    wr, sw = u(*cfg.road_half_width), u(*cfg.sidewalk_width)
    median = u() < cfg.median_prob
    median_half = 0.25  # half width of a median hedge / fence (m)
    # the ego car drives in (or near) the right lane; with a median, on its right of it
    u_cam = u(-0.75 * wr, -(median_half + 1.2)) if median and wr > median_half + 1.2 + 0.1 else u(-0.75 * wr, 0.2 * wr)
    c, s_ = math.cos(phi), math.sin(phi)

    def to_ego(s: float, lat: float) -> tuple[float, float]:
        sl, ul = s, lat - u_cam
        return c * sl - s_ * ul, s_ * sl + c * ul

    placed: list[tuple[float, float, float]] = [(0.0, 0.0, 3.0)]  # ego car keep-out circle (x, y, r)
    objects: list[_Object] = []

    def free(x: float, y: float, r: float) -> bool:
        return all((x - px) ** 2 + (y - py) ** 2 >= (r + pr) ** 2 for px, py, pr in placed)

    def add(obj: _Object) -> bool:
        x, y = obj.x, obj.y
        r = 0.5 * math.hypot(obj.l, obj.w)
        if not free(x, y, r):
            return False
        placed.append((x, y, r))
        objects.append(obj)
        return True

    def vehicle_kind() -> str:
        p = u()
        return "Truck" if p < cfg.truck_fraction else "Van" if p < cfg.truck_fraction + cfg.van_fraction else "Car"

    jp, jm = math.radians(cfg.parked_heading_jitter_deg), math.radians(cfg.moving_heading_jitter_deg)
    for side in (-1, 1):  # -1 = right side (parked along the traffic direction), +1 = left side
        s = u(-4.0, 8.0)
        for _ in range(rng.integers(cfg.parked_per_side[0], cfg.parked_per_side[1] + 1)):
            kind = vehicle_kind()
            car = _car(rng, kind, cfg, 0.0, 0.0, 0.0, False)
            s += car.l / 2
            if s > cfg.max_forward:
                break
            rel = u(-jp, jp)
            if u() < cfg.angled_parking_prob:  # angled / perpendicular bays and driveways: any heading
                rel = u(-math.pi / 2, math.pi / 2)
            along = 0.5 * (car.l * abs(math.cos(rel)) + car.w * abs(math.sin(rel)))  # footprint half-extents
            across = 0.5 * (car.l * abs(math.sin(rel)) + car.w * abs(math.cos(rel)))
            s += along - car.l / 2
            lat = side * (wr - across - u(0.1, 0.4))
            car.x, car.y = to_ego(s, lat)
            car.yaw = float(wrap_angle(torch.tensor(phi + (0 if side < 0 else math.pi) + rel)))
            add(car)
            s += along + u(*cfg.parked_gap)
    for _ in range(rng.integers(cfg.moving_cars[0], cfg.moving_cars[1] + 1)):
        lane = rng.choice([-1, 1])
        car = _car(rng, vehicle_kind(), cfg, 0.0, 0.0, 0.0, True)
        lat = lane * wr / 2 + u(-0.4, 0.4)
        if median:  # keep clear of the median
            lat = lane * max(abs(lat), median_half + car.w / 2 + 0.15)
        car.x, car.y = to_ego(u(4.0, cfg.max_forward), lat)
        car.yaw = float(wrap_angle(torch.tensor(phi + (0 if lane < 0 else math.pi) + u(-jm, jm))))
        add(car)
    if median:  # hedge / fence segments with gaps along the centre line, placed before the crossing car
        s = u(3.0, 10.0)
        while s < cfg.max_forward + 20:
            seg, mh = u(5.0, 20.0), u(*cfg.median_height)
            x, y = to_ego(s + seg / 2, 0.0)
            objects.append(_Object(None, x, y, phi, seg, 2 * median_half, mh, "Median",
                                   boxes=[(0, 0, mh / 2, seg / 2, median_half, mh / 2)]))
            s += seg + u(2.0, 10.0)
    if u() < cfg.crossing_prob and not median:
        car = _car(rng, "Car", cfg, 0.0, 0.0, 0.0, True)
        car.x, car.y = to_ego(u(10.0, 0.8 * cfg.max_forward), u(-wr, wr))
        car.yaw = float(wrap_angle(torch.tensor(phi + rng.choice([-1, 1]) * math.pi / 2 + u(-0.3, 0.3))))
        add(car)
    # at probability 1 no number is drawn, so the streets of data made before this knob come out the same
    with_pedestrians = cfg.pedestrian_prob >= 1.0 or u() < cfg.pedestrian_prob
    for _ in range(rng.integers(cfg.pedestrians[0], cfg.pedestrians[1] + 1) if with_pedestrians else 0):
        side = rng.choice([-1, 1])
        on_road = u() < 0.2
        lat = u(-wr, wr) if on_road else side * u(wr + 0.3, wr + sw - 0.3)
        x, y = to_ego(u(3.0, cfg.max_forward), lat)
        add(_pedestrian(rng, x, y, u(-math.pi, math.pi), on_road))
    for _ in range(rng.integers(cfg.poles[0], cfg.poles[1] + 1)):
        r, ph = u(0.06, 0.15), u(3.0, 8.0)
        x, y = to_ego(u(0.0, cfg.max_forward + 10), rng.choice([-1, 1]) * (wr + 0.4))
        add(_Object(None, x, y, 0.0, 2 * r, 2 * r, ph, "Pole", cylinders=[(0, 0, ph / 2, r, ph / 2, "up")]))
    for _ in range(rng.integers(cfg.trees[0], cfg.trees[1] + 1)):
        tr, th, cr, ch = u(0.12, 0.3), u(2.0, 3.5), u(1.0, 2.2), u(1.5, 4.0)
        x, y = to_ego(u(0.0, cfg.max_forward + 10), rng.choice([-1, 1]) * (wr + sw * u(0.5, 0.8)))
        parts = [(0, 0, th / 2, tr, th / 2, "up"), (0, 0, th - 0.3 + ch / 2, cr, ch / 2, "up")]
        if free(x, y, tr):  # canopies may overhang, trunks may not stand in anything
            placed.append((x, y, tr))
            objects.append(_Object(None, x, y, 0.0, 2 * cr, 2 * cr, th - 0.3 + ch, "Tree", cylinders=parts))
    for side in (-1, 1):  # building fronts / walls behind the sidewalks
        s = -15.0
        while s < cfg.max_forward + 40:
            seg = u(6.0, 25.0)
            p = u()
            outer = wr + sw
            if p < cfg.building_prob:
                depth, bh, setback = u(8.0, 15.0), u(4.0, 18.0), u(0.0, 3.0)
                lat = side * (outer + setback + depth / 2)
                kind, dims = "Building", (seg, depth, bh)
            elif p < cfg.building_prob + (1 - cfg.building_prob) * cfg.wall_prob:
                lat, kind, dims = side * (outer + 0.15), "Wall", (seg, 0.3, u(1.0, 2.5))
            else:
                kind = None
            if kind is not None:
                x, y = to_ego(s + seg / 2, lat)
                l, w, h = dims
                objects.append(_Object(None, x, y, phi, l, w, h, kind, boxes=[(0, 0, h / 2, l / 2, w / 2, h / 2)]))
            s += seg + u(0.0, 8.0)
    return objects, _Street(phi, wr, u_cam)


#: objects that rest on the road following its slope (the others stand upright, sunk to their lowest corner)
_FOLLOW_SLOPE = ("Car", "Van", "Truck", "Wall", "Median")


def _poses(objects: list[_Object], surface: RoadSurface) -> tuple[torch.Tensor, torch.Tensor]:
    """Each object's base point (N, 3) and rotation (N, 3, 3) (columns: forward, left, up) in the level frame.

    Vehicles, walls and medians rest on the road at their centre with their up axis along its normal; the
    others (pedestrians, poles, trees, buildings) stand upright, their base at the lowest road height under
    their footprint's corners so that no gap opens under them on a slope.
    """
    n = len(objects)
    if n == 0:
        return torch.zeros(0, 3, dtype=torch.float64), torch.zeros(0, 3, 3, dtype=torch.float64)
    f = dict(dtype=torch.float64)
    x = torch.tensor([ob.x for ob in objects], **f)
    y = torch.tensor([ob.y for ob in objects], **f)
    yaw = torch.tensor([ob.yaw for ob in objects], **f)
    half = torch.tensor([[ob.l / 2, ob.w / 2] for ob in objects], **f)
    follow = torch.tensor([(ob.name or ob.model) in _FOLLOW_SLOPE for ob in objects])
    c, s_ = torch.cos(yaw), torch.sin(yaw)
    signs = torch.tensor([[1.0, 1.0], [1.0, -1.0], [-1.0, 1.0], [-1.0, -1.0]], **f)
    cx = x[:, None] + signs[:, 0] * half[:, :1] * c[:, None] - signs[:, 1] * half[:, 1:] * s_[:, None]
    cy = y[:, None] + signs[:, 0] * half[:, :1] * s_[:, None] + signs[:, 1] * half[:, 1:] * c[:, None]
    lowest = surface.height(cx, cy).amin(1)
    z = torch.where(follow, surface.height(x, y), lowest)
    upright = torch.zeros(n, 3, 3, **f)
    upright[:, 0, 0], upright[:, 1, 0], upright[:, 0, 1], upright[:, 1, 1], upright[:, 2, 2] = c, s_, -s_, c, 1.0
    rot = torch.where(follow[:, None, None], surface_frame(surface, x, y, yaw), upright)
    return torch.stack((x, y, z), dim=-1), rot


def _primitives(objects: list[_Object], surface: RoadSurface, rig: Rig) -> Primitives:
    """Object parts -> camera-frame primitives, batched over all parts."""
    base, rot = _poses(objects, surface)
    boxes = [(i, *part) for i, ob in enumerate(objects) for part in ob.boxes]
    cyls = [(i, *part[:5], part[5] == "up") for i, ob in enumerate(objects) for part in ob.cylinders]
    f = dict(dtype=torch.float64)
    b = torch.tensor([r[1:] for r in boxes], **f).reshape(-1, 6)
    bo = torch.tensor([r[0] for r in boxes], dtype=torch.int64)
    k = torch.tensor([r[1:6] for r in cyls], **f).reshape(-1, 5)
    up = torch.tensor([r[6] for r in cyls], dtype=torch.bool)
    co = torch.tensor([r[0] for r in cyls], dtype=torch.int64)

    def to_cam(owner: torch.Tensor, local: torch.Tensor) -> torch.Tensor:
        return rig.to_camera(base[owner] + torch.einsum("nij,nj->ni", rot[owner], local))

    axes_cam = rig.dir_to_camera(rot.transpose(1, 2))  # (N, 3, 3): rows = forward, left, up in camera coordinates
    cyl_axis = torch.where(up[:, None], axes_cam[co, 2], axes_cam[co, 1])
    g = dict(dtype=torch.float32)
    return Primitives(
        to_cam(bo, b[:, :3]).to(**g), axes_cam[bo].to(**g), b[:, 3:].to(**g), bo,
        to_cam(co, k[:, :3]).to(**g), cyl_axis.to(**g), k[:, 3].to(**g), k[:, 4].to(**g), co,
    )  # fmt: skip


# ----------------------------------------------------------------------------------------------- ray casting


def _pixel_rects(corners: torch.Tensor, camera: PinholeCamera) -> torch.Tensor:
    """Conservative pixel rectangles (N, 4) ``(u0, u1, v0, v1)`` (inclusive) of solids with bounding corners (N, 8, 3).

    Solids entirely behind the near plane get an empty rectangle, solids crossing it the whole image.
    """
    z = corners[..., 2]
    front = z > _NEAR
    uv = camera.project(corners.clamp(min=torch.tensor([-math.inf, -math.inf, _NEAR])))
    big = torch.tensor([camera.width, camera.height], dtype=uv.dtype)
    lo = uv.amin(1).floor().clamp(min=torch.zeros(2), max=big)
    hi = uv.amax(1).floor().clamp(min=-torch.ones(2), max=big - 1)
    rect = torch.stack((lo[:, 0], hi[:, 0], lo[:, 1], hi[:, 1]), dim=1)
    partial = front.any(1) & ~front.all(1)
    rect[partial] = torch.tensor([0.0, camera.width - 1, 0.0, camera.height - 1])
    rect[~front.any(1)] = torch.tensor([1.0, 0.0, 1.0, 0.0])  # empty
    return rect


def _ray_boxes(d: torch.Tensor, centre: torch.Tensor, axes: torch.Tensor, half: torch.Tensor) -> torch.Tensor:
    """Entry distances (G, P, K) of rays from the origin ``d`` (G, P, 3) into boxes (G, K, ...); inf = miss.

    Slab test in each box's local frame; rays are scaled to z = 1, so the distance is planar depth.
    """
    o = -torch.einsum("gkij,gkj->gki", axes, centre).unsqueeze(1)  # (G, 1, K, 3) origin in local coordinates
    dl = torch.einsum("gpj,gkij->gpki", d, axes)  # (G, P, K, 3)
    inv = 1.0 / dl
    h = half.unsqueeze(1)
    t1, t2 = (-h - o) * inv, (h - o) * inv
    near = torch.minimum(t1, t2).amax(-1)
    far = torch.maximum(t1, t2).amin(-1)
    hit = (far >= near) & (near > _NEAR)
    return torch.where(hit, near, torch.full_like(near, math.inf))


def _ray_cylinders(d: torch.Tensor, centre: torch.Tensor, axis: torch.Tensor, radius: torch.Tensor, half: torch.Tensor) -> torch.Tensor:
    """Entry distances (G, P, K) of rays from the origin ``d`` (G, P, 3) into capped cylinders (G, K, ...); inf = miss."""
    o = -centre  # (G, K, 3) origin relative to the centre
    oa = (o * axis).sum(-1).unsqueeze(1)  # (G, 1, K)
    da = torch.einsum("gpj,gkj->gpk", d, axis)  # (G, P, K)
    o_perp = (o - (o * axis).sum(-1, keepdim=True) * axis).unsqueeze(1)  # (G, 1, K, 3)
    d_perp = d.unsqueeze(2) - da.unsqueeze(-1) * axis.unsqueeze(1)  # (G, P, K, 3)
    a = (d_perp * d_perp).sum(-1)
    b = 2 * (d_perp * o_perp).sum(-1)
    c = (o_perp * o_perp).sum(-1) - (radius * radius).unsqueeze(1)
    disc = b * b - 4 * a * c
    t_side = (-b - disc.clamp(min=0).sqrt()) / (2 * a)
    ok_side = (disc >= 0) & (t_side > _NEAR) & ((oa + t_side * da).abs() <= half.unsqueeze(1))
    best = torch.where(ok_side, t_side, torch.full_like(t_side, math.inf))
    for cap in (half, -half):
        t_cap = (cap.unsqueeze(1) - oa) / da
        ok = (t_cap > _NEAR) & (a * t_cap * t_cap + b * t_cap + c <= 0)
        best = torch.where(ok & (t_cap < best), t_cap, best)
    return best


def ground_depth(camera: PinholeCamera, surface: RoadSurface, rig: Rig) -> torch.Tensor:
    """(H, W) float32 planar depth of the road surface seen through each pixel centre (``inf``: sky), metres."""
    rays = camera.pixel_rays(dtype=torch.float64)  # z = 1: the ray parameter is the planar depth
    return surface.intersect(rig.centre, rig.dir_to_level(rays)).float()


def raycast(
    camera: PinholeCamera,
    prims: Primitives,
    n_objects: int,
    road_depth: torch.Tensor,
    tile: tuple[int, int] = (8, 16),
    budget: int = 1 << 19,
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]:
    """Render planar depth and object visibility.

    Args:
        camera: the pinhole camera (rays through pixel centres).
        prims: camera-frame primitives owned by objects ``0 .. n_objects-1``.
        n_objects: number of objects.
        road_depth: (H, W) planar depth of the road surface per pixel (metres, ``inf`` = none), e.g.
            :func:`ground_depth`.
        tile: (rows, columns) of a culling tile.
        budget: max (pixel, primitive) pairs evaluated at once (bounds memory).
    Returns:
        depth (H, W) float32 metres (+inf = no surface), owner (H, W) int64 (object index, -1 = ground or sky),
        self_pixels (n_objects,) int64 pixels each object covers when drawn alone,
        self_rect (n_objects, 4) int64 ``(u0, v0, u1, v1)`` inclusive bounds of those pixels (u0 > u1 if none).
    """
    H, W = camera.height, camera.width
    th, tw = tile
    ny, nx = -(-H // th), -(-W // tw)
    rays = PinholeCamera(nx * tw, ny * th, camera.fx, camera.fy, camera.cx, camera.cy).pixel_rays()  # padded grid
    rays = rays.reshape(ny, th, nx, tw, 3).permute(0, 2, 1, 3, 4).reshape(ny * nx, th * tw, 3)
    pix_v = torch.arange(ny * th).reshape(ny, 1, th, 1).expand(ny, nx, th, tw).reshape(ny * nx, th * tw)
    pix_u = torch.arange(nx * tw).reshape(1, nx, 1, tw).expand(ny, nx, th, tw).reshape(ny * nx, th * tw)
    tile_u0 = (torch.arange(nx) * tw).repeat(ny)
    tile_v0 = (torch.arange(ny) * th).repeat_interleave(nx)

    best_t = torch.full((ny * nx, th * tw), math.inf)
    best_owner = torch.full((ny * nx, th * tw), -1, dtype=torch.int64)
    keys = []  # (pixel, object) pairs where the object is hit, for the per-object "drawn alone" masks

    signs = torch.tensor([[sa, sb, sc] for sa in (-1, 1) for sb in (-1, 1) for sc in (-1, 1)], dtype=torch.float32)
    box_corners = prims.box_centre[:, None] + torch.einsum("cj,nj,nji->nci", signs, prims.box_half, prims.box_axes)
    ax = prims.cyl_axis
    p1 = torch.linalg.cross(ax, torch.where(ax[:, 1:2].abs() > 0.9, torch.tensor([1.0, 0, 0]), torch.tensor([0, 1.0, 0])))
    p1 = p1 / p1.norm(dim=-1, keepdim=True)
    frame = torch.stack((ax, p1, torch.linalg.cross(ax, p1)), dim=1)  # (K, 3, 3)
    ext = torch.stack((prims.cyl_half, prims.cyl_radius, prims.cyl_radius), dim=-1)
    cyl_corners = prims.cyl_centre[:, None] + torch.einsum("cj,nj,nji->nci", signs, ext, frame)

    for kind, corners, owner in (("box", box_corners, prims.box_owner), ("cyl", cyl_corners, prims.cyl_owner)):
        if len(owner) == 0:
            continue
        r = _pixel_rects(corners, camera)
        nonempty = (r[:, 0] <= r[:, 1]) & (r[:, 2] <= r[:, 3])
        overlap = nonempty[None] & (
            (r[None, :, 1] >= tile_u0[:, None]) & (r[None, :, 0] <= tile_u0[:, None] + tw - 1)
            & (r[None, :, 3] >= tile_v0[:, None]) & (r[None, :, 2] <= tile_v0[:, None] + th - 1)
        )  # (T, N) fmt: skip
        counts = overlap.sum(1)
        order = torch.argsort(counts, descending=True)
        order = order[counts[order] > 0]
        start = 0
        while start < len(order):
            kmax = int(counts[order[start]])
            g = max(1, budget // (kmax * th * tw))
            tiles = order[start : start + g]
            start += g
            idx = torch.argsort(overlap[tiles].to(torch.int8), dim=1, descending=True, stable=True)[:, :kmax]  # (G, K)
            valid = torch.gather(overlap[tiles], 1, idx)
            d = rays[tiles]
            if kind == "box":
                t = _ray_boxes(d, prims.box_centre[idx], prims.box_axes[idx], prims.box_half[idx])
            else:
                t = _ray_cylinders(d, prims.cyl_centre[idx], prims.cyl_axis[idx], prims.cyl_radius[idx], prims.cyl_half[idx])
            t = torch.where(valid.unsqueeze(1), t, torch.full_like(t, math.inf))
            own = owner[idx]  # (G, K)
            tmin, arg = t.min(-1)
            closer = tmin < best_t[tiles]
            best_t[tiles] = torch.where(closer, tmin, best_t[tiles])
            best_owner[tiles] = torch.where(closer, torch.gather(own, 1, arg), best_owner[tiles])
            gi, pi, ki = torch.nonzero(torch.isfinite(t), as_tuple=True)
            pixel = (pix_v[tiles][gi, pi] * (nx * tw) + pix_u[tiles][gi, pi])
            keys.append(pixel * n_objects + own[gi, ki])

    def unpad(x: torch.Tensor) -> torch.Tensor:
        return x.reshape(ny, nx, th, tw).permute(0, 2, 1, 3).reshape(ny * th, nx * tw)[:H, :W]

    depth, owner_map = unpad(best_t), unpad(best_owner)
    t_ground = road_depth.to(depth.dtype)
    ground = t_ground < depth
    depth = torch.minimum(depth, t_ground)
    owner_map = torch.where(ground, torch.full_like(owner_map, -1), owner_map)
    far = depth > FAR_PLANE
    depth = torch.where(far, torch.full_like(depth, math.inf), depth)
    owner_map = torch.where(far, torch.full_like(owner_map, -1), owner_map)

    keys_t = torch.unique(torch.cat(keys)) if keys else torch.zeros(0, dtype=torch.int64)
    obj = keys_t % n_objects
    pix = keys_t // n_objects
    pu, pv = pix % (nx * tw), pix // (nx * tw)
    inside = (pu < W) & (pv < H)
    obj, pu, pv = obj[inside], pu[inside], pv[inside]
    self_pixels = torch.bincount(obj, minlength=n_objects)
    big = torch.iinfo(torch.int64).max
    rect = torch.stack(
        (
            torch.full((n_objects,), big).scatter_reduce(0, obj, pu, "amin"),
            torch.full((n_objects,), big).scatter_reduce(0, obj, pv, "amin"),
            torch.full((n_objects,), -1).scatter_reduce(0, obj, pu, "amax"),
            torch.full((n_objects,), -1).scatter_reduce(0, obj, pv, "amax"),
        ),
        dim=1,
    )
    return depth.float(), owner_map, self_pixels, rect


# ----------------------------------------------------------------------------------------------- labels


def _label_boxes(objects: list[_Object], surface: RoadSurface, rig: Rig) -> tuple[torch.Tensor, torch.Tensor]:
    """KITTI-convention label boxes of ``objects``: ego boxes (M, 7) float64 ``(x, y, z, l, w, h, yaw)`` and
    the residual tilt (M, 2) ``(rx, rz)`` radians.

    The box keeps the object's dimensions and geometric centre; ``yaw`` is the heading's direction in the
    ego x-y plane (the camera's x-z plane); the tilt the upright box leaves out is the object's up axis
    leaning, in the camera frame, towards camera +z (``rx``) and towards camera +x (``rz``).
    """
    base, rot = _poses(objects, surface)
    h = torch.tensor([ob.h for ob in objects], dtype=torch.float64)
    centre = cam_to_ego(rig.to_camera(base + rot[:, :, 2] * (h / 2)[:, None]))
    forward = cam_to_ego(rig.dir_to_camera(rot[:, :, 0]))
    up = rig.dir_to_camera(rot[:, :, 2])
    yaw = torch.atan2(forward[:, 1], forward[:, 0])
    lwh = torch.tensor([[ob.l, ob.w, ob.h] for ob in objects], dtype=torch.float64).reshape(-1, 3)
    tilt = torch.stack((torch.atan2(up[:, 2], -up[:, 1]), torch.atan2(up[:, 0], -up[:, 1])), dim=-1)
    return torch.cat((centre, lwh, yaw[:, None]), dim=-1), tilt


def _box_corners_cam(box: torch.Tensor) -> torch.Tensor:
    """The 8 corners (8, 3) of an upright ego box ``(x, y, z, l, w, h, yaw)`` (7,), in the camera frame."""
    signs = torch.tensor([[sa, sb, sc] for sa in (-1, 1) for sb in (-1, 1) for sc in (-1, 1)], dtype=box.dtype)
    local = signs * box[3:6] / 2
    c, s_ = torch.cos(box[6]), torch.sin(box[6])
    rotated = torch.stack((c * local[:, 0] - s_ * local[:, 1], s_ * local[:, 0] + c * local[:, 1], local[:, 2]), -1)
    return ego_to_cam(box[:3] + rotated)


def truncation_ratio(corners: torch.Tensor, camera: PinholeCamera) -> float:
    """Fraction of the label box's projected 2D rectangle (from its 8 camera-frame corners) outside the image.

    A box that reaches behind the camera (a corner with z <= 5 cm) counts as fully truncated (1.0).
    """
    if bool((corners[:, 2] <= _NEAR).any()):
        return 1.0
    uv = camera.project(corners)
    u0, v0 = uv.amin(0).tolist()
    u1, v1 = uv.amax(0).tolist()
    area = max(u1 - u0, 1e-9) * max(v1 - v0, 1e-9)
    iw = max(0.0, min(u1, camera.width) - max(u0, 0.0))
    ih = max(0.0, min(v1, camera.height) - max(v0, 0.0))
    return float(min(1.0, max(0.0, 1.0 - iw * ih / area)))


def _relief_and_rig(cfg: GeneratorConfig, street: _Street, seed: int, index: int) -> tuple[RoadSurface, Rig]:
    """The frame's road surface and ego pose, from their own random stream (so the layout of a frame is the
    same under every relief preset)."""
    rng = np.random.default_rng([int(seed), int(index), 1])
    profile = sample_profile(rng, cfg.grade_std_pct, cfg.grade_max_pct, cfg.grade_correlation, cfg.grade_length_m,
                             cfg.vertical_curve_radius_m)  # fmt: skip
    cross = sample_cross_section(rng, street.wr, cfg.cross_slope_pct, cfg.superelevation_prob, cfg.superelevation_pct)
    surface = RoadSurface(street.phi, street.l_ego, *profile, *cross)
    rig = sample_rig(rng, surface, cfg.camera_height, cfg.pitch_offset_deg, cfg.pitch_std_deg, cfg.pitch_per_g_deg,
                     cfg.accel_std_g, cfg.roll_offset_deg, cfg.roll_std_deg)  # fmt: skip
    return surface, rig


def world_to_camera(rig: Rig, foot_height: float) -> torch.Tensor:
    """(4, 4) float64 world->camera matrix of a rig, the world being the level frame with its origin moved to the
    ego's foot on the road (x forward, y left, z up; so the level ground under the ego is ``world z = 0``)."""
    m = torch.eye(4, dtype=torch.float64)
    m[:3, :3] = rig.dir_to_camera(torch.eye(3, dtype=torch.float64)).T  # columns: the world axes in camera coordinates
    centre = rig.centre - torch.tensor([0.0, 0.0, foot_height], dtype=torch.float64)
    m[:3, 3] = -m[:3, :3] @ centre
    return m


def _foot_height(surface: RoadSurface) -> float:
    zero = torch.zeros(1, dtype=torch.float64)
    return float(surface.height(zero, zero)[0])


def frame_pose(cfg: GeneratorConfig, seed: int, index: int) -> torch.Tensor:
    """The (4, 4) world->camera matrix of frame ``index`` (:func:`world_to_camera`), without rendering it."""
    _, street = _layout(np.random.default_rng([int(seed), int(index)]), cfg)
    surface, rig = _relief_and_rig(cfg, street, seed, index)
    return world_to_camera(rig, _foot_height(surface))


def generate_frame(cfg: GeneratorConfig, seed: int, index: int) -> SyntheticFrame:
    """Generate frame ``index`` of the sequence with ``seed`` (deterministic in both).

    Objects with at least one visible pixel are labelled; those with fewer than
    ``cfg.dontcare_min_pixels`` visible pixels or truncated more than ``cfg.dontcare_max_truncation`` are
    labelled ``DontCare`` (their class kept as ``orig_label``), as in Virtual KITTI.
    """
    rng = np.random.default_rng([int(seed), int(index)])
    camera = cfg.camera()
    objects, street = _layout(rng, cfg)
    surface, rig = _relief_and_rig(cfg, street, seed, index)
    prims = _primitives(objects, surface, rig)
    depth, owner, self_pixels, rect = raycast(camera, prims, len(objects), ground_depth(camera, surface, rig))
    visible = torch.bincount(owner[owner >= 0], minlength=len(objects))

    keep = [i for i, ob in enumerate(objects) if ob.name is not None and visible[i] > 0]
    remap = torch.full((len(objects) + 1,), -1, dtype=torch.int64)
    remap[torch.tensor(keep, dtype=torch.int64)] = torch.arange(len(keep))
    instance = remap[owner]  # -1 stays -1 (index -1 is the extra last slot)
    labels = []
    if keep:
        ego, tilt = _label_boxes([objects[i] for i in keep], surface, rig)
        loc, hwl, ry = ego_to_kitti_boxes(ego)
        alpha = wrap_angle(ry - torch.atan2(loc[:, 0], loc[:, 2]))
        occupancy = visible[keep].double() / self_pixels[keep].double()
        occ_level = occlusion_level(occupancy, tuple(cfg.occlusion_thresholds))
        for j, i in enumerate(keep):
            ob = objects[i]
            truncr = truncation_ratio(_box_corners_cam(ego[j]).float(), camera)
            t_lo, t_hi = cfg.truncation_thresholds
            dontcare = int(visible[i]) < cfg.dontcare_min_pixels or truncr > cfg.dontcare_max_truncation
            u0, v0, u1, v1 = rect[i].tolist()
            labels.append(
                dict(
                    frame=index, tid=j, label="DontCare" if dontcare else ob.name,
                    truncated=0 if truncr < t_lo else 1 if truncr < t_hi else 2, occluded=int(occ_level[j]),
                    alpha=float(alpha[j]), l=u0, t=v0, r=u1, b=v1,
                    w3d=ob.w, h3d=ob.h, l3d=ob.l, x3d=float(loc[j, 0]), y3d=float(loc[j, 1]), z3d=float(loc[j, 2]),
                    ry=float(ry[j]), rx=float(tilt[j, 0]), rz=float(tilt[j, 1]), truncr=truncr, occupr=float(occupancy[j]),
                    orig_label=ob.name, moving=int(ob.moving), model=ob.model, color=str(rng.choice(_COLORS)),
                )
            )  # fmt: skip
    return SyntheticFrame(
        depth=depth,
        instance=instance,
        ground=(owner == -1) & torch.isfinite(depth),
        camera=camera,
        labels=labels,
        self_pixels=self_pixels[keep] if keep else torch.zeros(0, dtype=torch.int64),
        rgb=_shade(depth, owner, objects, rng),
        world_to_camera=world_to_camera(rig, _foot_height(surface)),
    )


_CLASS_RGB = {"Car": (200, 40, 40), "Van": (200, 120, 40), "Truck": (160, 90, 30), "Pedestrian": (230, 200, 40),
              "Pole": (120, 120, 140), "Tree": (40, 140, 50), "Building": (150, 130, 120), "Wall": (170, 160, 150),
              "Median": (60, 120, 60)}  # fmt: skip


def _shade(depth: torch.Tensor, owner: torch.Tensor, objects: list[_Object], rng) -> np.ndarray:
    """A simple RGB rendering (H, W, 3) uint8: class colours faded with distance, grey road, blue sky."""
    palette = torch.tensor([_CLASS_RGB.get(ob.name or ob.model, (128, 128, 128)) for ob in objects] + [(90, 90, 95)],
                           dtype=torch.float32).reshape(-1, 3)  # fmt: skip
    palette[:-1] *= torch.from_numpy(rng.uniform(0.7, 1.1, (len(objects), 1))).float()
    img = palette[owner]  # owner -1 -> the last (road) colour
    fade = torch.exp(-depth.clamp(max=1e4) / 120.0).unsqueeze(-1)
    sky = torch.tensor([135.0, 180.0, 235.0])
    img = fade * img + (1 - fade) * sky
    return img.clamp(0, 255).to(torch.uint8).numpy()


# ----------------------------------------------------------------------------------------------- datasets on disk


def _format_row(lab: dict) -> str:
    out = []
    for c in MOT_COLUMNS:
        v = lab[c]
        out.append(f"{v:.6f}" if isinstance(v, float) else str(v))
    return " ".join(out)


def _manifest_path(root: Path, world: str) -> Path:
    return root / f"manifest_{world}.json"


def generate_dataset(
    out: str | Path,
    frames: int,
    seed: int,
    cfg: GeneratorConfig | None = None,
    world: str = "synth",
    variation: str = "clone",
    progress: bool = True,
) -> dict:
    """Generate ``frames`` frames into ``out`` in the Virtual KITTI 1.3.1 layout and return their statistics.

    Writes ``vkitti_1.3.1_{depthgt,rgb}/<world>/<variation>/<frame:05d>.png``,
    ``vkitti_1.3.1_{motgt,extrinsicsgt}/<world>_<variation>.txt`` and, last, ``manifest_<world>.json`` (generator
    parameters, seed, camera, statistics, and ``files``: the SHA-256 of each depth PNG and of the label and
    extrinsics files, by path relative to ``out``).
    """
    cfg = cfg or GeneratorConfig()
    out = Path(out)
    depth_dir = out / "vkitti_1.3.1_depthgt" / world / variation
    rgb_dir = out / "vkitti_1.3.1_rgb" / world / variation
    mot = out / "vkitti_1.3.1_motgt" / f"{world}_{variation}.txt"
    extrinsics = extrinsics_path(out, world, variation)
    rgb_dir.mkdir(parents=True, exist_ok=True)
    mot.parent.mkdir(parents=True, exist_ok=True)
    all_labels, poses = [], []
    rows = [" ".join(MOT_COLUMNS)]
    threads = torch.get_num_threads()
    torch.set_num_threads(1)  # per-frame tensors are small: extra intra-op threads only add contention
    try:
        for i in tqdm(range(frames), desc=f"synthetic {world}", disable=not progress, unit="frame"):
            f = generate_frame(cfg, seed, i)
            write_depth_png_cm(depth_dir / f"{i:05d}.png", f.depth)
            Image.fromarray(f.rgb).save(rgb_dir / f"{i:05d}.png")
            rows += [_format_row(lab) for lab in f.labels]
            all_labels.append(f.labels)
            poses.append(f.world_to_camera)
    finally:
        torch.set_num_threads(threads)
    mot.write_text("\n".join(rows) + "\n")
    _write_extrinsics(extrinsics, poses)
    read_by_the_reader = [depth_dir / f"{i:05d}.png" for i in range(frames)] + [mot, extrinsics]
    checksums = {p.relative_to(out).as_posix(): sha256_file(p) for p in read_by_the_reader}
    stats = dataset_statistics(all_labels)
    cam = cfg.camera()
    manifest = dict(
        format="vkitti_1.3.1",
        world=world,
        variation=variation,
        frames=frames,
        seed=seed,
        generator=asdict(cfg),
        camera=dict(width=cam.width, height=cam.height, fx=cam.fx, fy=cam.fy, cx=cam.cx, cy=cam.cy),
        statistics=stats,
        files=checksums,
    )
    _manifest_path(out, world).write_text(json.dumps(manifest, indent=2))
    return stats


def _write_extrinsics(path: Path, poses: list[torch.Tensor]) -> None:
    """Virtual KITTI 1.3.1's extrinsics file: a header, then per frame its index and the 4x4 matrix row by row."""
    path.parent.mkdir(parents=True, exist_ok=True)
    rows = [" ".join(EXTRINSICS_COLUMNS)] + [" ".join([str(i)] + [f"{v:.9g}" for v in m.flatten().tolist()]) for i, m in enumerate(poses)]
    path.write_text("\n".join(rows) + "\n")


def _split_paths(root: Path, world: str, variation: str) -> list[Path]:
    """Everything :func:`generate_dataset` writes for one split (its manifest last)."""
    return [root / "vkitti_1.3.1_depthgt" / world, root / "vkitti_1.3.1_rgb" / world,
            root / "vkitti_1.3.1_motgt" / f"{world}_{variation}.txt", extrinsics_path(root, world, variation),
            _manifest_path(root, world)]  # fmt: skip


def _remove_split(root: Path, world: str, variation: str) -> None:
    for p in _split_paths(root, world, variation):
        if p.is_dir():
            shutil.rmtree(p)
        elif p.exists():
            p.unlink()


def regenerate_from_manifest(manifest: str | Path, progress: bool = True) -> dict:
    """Regenerate the split a manifest describes (same generator, seed and frame count) into its folder.

    The generator is deterministic in (parameters, seed, frame), so this rewrites the files the manifest
    lists; used to repair a split whose files the dataset check found corrupt.
    """
    manifest = Path(manifest)
    try:
        spec = json.loads(manifest.read_text())
        world, variation, frames, seed = spec["world"], spec["variation"], int(spec["frames"]), int(spec["seed"])
        cfg = GeneratorConfig(**spec["generator"])
    except (OSError, ValueError, KeyError, TypeError) as e:
        raise CorruptDataError(f"{manifest}: not a readable synthetic-split manifest ({e}); delete the split and "
                               "let the next run generate it") from e  # fmt: skip
    root = manifest.parent
    _remove_split(root, world, variation)
    return generate_dataset(root, frames, seed, cfg, world, variation, progress)


def world_generator(generator: dict | None, relief: dict | None = None, overrides: dict | None = None) -> GeneratorConfig:
    """The generator of one world: the shared ``generator`` fields, the relief preset's over them, and the world's
    own ``overrides`` over both (as ``data.prepare`` of ``conf/data/synthetic.yaml`` composes them)."""
    return GeneratorConfig(**{**(generator or {}), **(relief or {}), **(overrides or {})})


def _recorded_generator(manifest: dict) -> dict | None:
    """A manifest's generator fields, with the fields added to :class:`GeneratorConfig` after it was written at
    their defaults (a field is only added with a default that generates what the generator made before it)."""
    recorded = manifest.get("generator")
    if not isinstance(recorded, dict):
        return recorded
    return {**json.loads(json.dumps(asdict(GeneratorConfig()))), **recorded}


def _generate_split(root: str, frames: int, seed: int, cfg: GeneratorConfig, world: str, variation: str, progress: bool) -> dict:
    """One split, removed again if its generation fails or is interrupted (a worker process's job)."""
    torch.set_num_threads(1)
    try:
        return generate_dataset(root, frames, seed, cfg, world, variation, progress=progress)
    except BaseException:
        _remove_split(Path(root), world, variation)
        raise


def ensure_synthetic_dataset(
    root: str | Path,
    splits: dict[str, dict],
    generator: dict | None = None,
    relief: dict | None = None,
    read: list | None = None,
    variation: str = "clone",
    workers: int = 1,
) -> None:
    """Generate the synthetic splits under ``root`` unless they already exist with the same parameters.

    Args:
        root: dataset folder (a Virtual KITTI 1.3.1 root).
        splits: ``{world: {"frames": N, "seed": S}}``, e.g. ``{"train": {"frames": 400, "seed": 0}, ...}``;
            seeds must differ between the splits read so that no frame is shared. A split may add ``"generator":
            {field: value}``, overrides for that world only (worlds with other street statistics, as Virtual
            KITTI's worlds differ, and a held-out test world).
        generator: :class:`GeneratorConfig` fields shared by all splits.
        relief: :class:`GeneratorConfig` fields of the relief preset (road relief, the ego's pose), applied over
            ``generator`` and under a split's own overrides (``conf/relief/``).
        read: the worlds the datasets read (nested lists are flattened); only those splits are generated
            (``None``: all). A world that is read but has no split is an error.
        variation: the variation folder name.
        workers: splits generated in parallel by this many processes (each with one torch thread).
    Raises ``ConfigurationError`` (a ``ValueError``) if a split exists but was generated with other
    parameters or without a manifest (delete it, or point ``root`` elsewhere). A generation that fails or is
    interrupted removes its partial split, so the next run starts it again.
    """
    root = Path(root)
    wanted = list(splits)
    if read is not None:
        flat = [w for item in read for w in (item if isinstance(item, (list, tuple)) else [item])]
        missing = sorted(set(flat) - set(splits))
        if missing:
            raise ConfigurationError(f"the datasets read worlds {missing} that data.prepare.splits does not define "
                                     f"(defined: {sorted(splits)})")  # fmt: skip
        wanted = [w for w in splits if w in set(flat)]
    seeds = [int(splits[w]["seed"]) for w in wanted]
    if len(set(seeds)) != len(seeds):
        raise ConfigurationError(f"synthetic splits must use distinct seeds, got {({w: splits[w] for w in wanted})}")
    todo = []
    for world in wanted:
        spec = splits[world]
        overrides = dict(spec.get("generator") or {})
        if "scale" in overrides:
            raise ConfigurationError(f"split {world!r} overrides the image scale; all splits share data.prepare.generator.scale")
        cfg = world_generator(generator, relief, overrides)
        wanted_gen = json.loads(json.dumps(asdict(cfg)))
        manifest = _manifest_path(root, world)
        if manifest.is_file():
            have = json.loads(manifest.read_text())
            same = (_recorded_generator(have), have.get("frames"), have.get("seed")) == (wanted_gen, int(spec["frames"]), int(spec["seed"]))
            if same:
                extrinsics = extrinsics_path(root, world, variation)
                if not extrinsics.is_file():  # a split made before the poses were written: add them (no re-rendering)
                    print(f"Adding the camera poses of the synthetic {world!r} split ({extrinsics})")
                    _write_extrinsics(extrinsics, [frame_pose(cfg, int(spec["seed"]), i) for i in range(int(spec["frames"]))])
                continue
            raise ConfigurationError(
                f"synthetic split {world!r} in {root.absolute()} was generated with other parameters "
                f"({manifest.absolute()}); delete {root.absolute()} to regenerate it, or set another data root "
                "(DATADIR or paths.data_dir)"
            )
        if (root / "vkitti_1.3.1_depthgt" / world).exists():
            raise ConfigurationError(
                f"{(root / 'vkitti_1.3.1_depthgt' / world).absolute()} exists but has no {manifest.name} (not made "
                f"by this generator, or its generation was cut short); delete {root.absolute()} to regenerate it"
            )
        todo.append((world, int(spec["frames"]), int(spec["seed"]), cfg))
    if not todo:
        return
    total = sum(t[1] for t in todo)
    print(f"Generating {len(todo)} synthetic split(s) ({', '.join(t[0] for t in todo)}; {total} frames) into "
          f"{root.resolve()} with {min(workers, len(todo))} process(es)")  # fmt: skip
    if workers <= 1 or len(todo) == 1:
        for world, frames, seed, cfg in todo:
            print(f"Generating the synthetic {world!r} split ({frames} frames, seed {seed})")
            print(format_statistics(_generate_split(str(root), frames, seed, cfg, world, variation, True)))
        return
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor, as_completed

    # spawn: a forked child would inherit the parent's torch thread pools
    with ProcessPoolExecutor(min(workers, len(todo)), mp_context=mp.get_context("spawn")) as pool:
        jobs = {pool.submit(_generate_split, str(root), frames, seed, cfg, world, variation, False): (world, frames)
                for world, frames, seed, cfg in todo}  # fmt: skip
        with tqdm(total=total, desc="synthetic splits", unit="frame") as bar:
            for job in as_completed(jobs):
                world, frames = jobs[job]
                stats = job.result()
                bar.update(frames)
                bar.write(f"{world}: " + format_statistics(stats).replace("\n", f"\n{world}: "))


def dataset_statistics(labels: list[list[dict]], max_distance: float = 80.0, bin_m: float = 10.0) -> dict:
    """Statistics of generated labels (one list of MOT dicts per frame), counting only ``Car`` rows.

    Returns cars per frame (mean/min/max), a histogram of BEV distance from the camera (metres),
    fraction of cars with occlusion level >= 1 and >= 2, fraction beyond 40 m forward or 20 m lateral,
    and counts per label.
    """
    per_frame = [sum(lab["label"] == "Car" for lab in f) for f in labels]
    cars = [lab for f in labels for lab in f if lab["label"] == "Car"]
    dist = np.array([math.hypot(c["x3d"], c["z3d"]) for c in cars])
    edges = np.arange(0.0, max_distance + bin_m, bin_m)
    hist, _ = np.histogram(np.minimum(dist, max_distance - 1e-6), bins=edges)
    counts: dict[str, int] = {}
    for f in labels:
        for lab in f:
            counts[lab["label"]] = counts.get(lab["label"], 0) + 1
    n = max(len(cars), 1)
    return dict(
        frames=len(labels),
        cars_per_frame=dict(mean=float(np.mean(per_frame)) if per_frame else 0.0,
                            min=int(min(per_frame, default=0)), max=int(max(per_frame, default=0))),  # fmt: skip
        distance_histogram={f"{int(a)}-{int(b)}" if b < max_distance else f">={int(a)}": int(h)
                            for a, b, h in zip(edges[:-1], edges[1:], hist)},  # fmt: skip
        fraction_occluded=sum(c["occluded"] >= 1 for c in cars) / n,
        fraction_largely_occluded=sum(c["occluded"] >= 2 for c in cars) / n,
        fraction_beyond_40m_forward=sum(c["z3d"] > 40 for c in cars) / n,
        fraction_beyond_20m_lateral=sum(abs(c["x3d"]) > 20 for c in cars) / n,
        label_counts=counts,
    )


def format_statistics(stats: dict) -> str:
    """Human-readable lines for :func:`dataset_statistics` output."""
    c = stats["cars_per_frame"]
    hist = "  ".join(f"{k} m: {v}" for k, v in stats["distance_histogram"].items())
    return (
        f"frames: {stats['frames']}\n"
        f"cars per frame: mean {c['mean']:.2f}, min {c['min']}, max {c['max']}\n"
        f"car distance histogram: {hist}\n"
        f"fraction of cars occluded (level >= 1): {stats['fraction_occluded']:.3f}, "
        f"largely (level 2): {stats['fraction_largely_occluded']:.3f}\n"
        f"fraction beyond 40 m forward: {stats['fraction_beyond_40m_forward']:.3f}, "
        f"beyond 20 m lateral: {stats['fraction_beyond_20m_lateral']:.3f}\n"
        f"labels: {stats['label_counts']}"
    )


def main(argv: list[str] | None = None) -> None:
    """Command line: generate one synthetic sequence (or regenerate one from its manifest) and print its statistics."""
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--out", help="output folder (a Virtual KITTI 1.3.1 root)")
    p.add_argument("--frames", type=int)
    p.add_argument("--seed", type=int)
    p.add_argument("--scale", type=float, default=GeneratorConfig.scale, help="image scale relative to 1242x375")
    p.add_argument("--world", default="synth", help="world folder name (e.g. train / test)")
    p.add_argument("--from-manifest", type=Path, metavar="MANIFEST",
                   help="regenerate the split that MANIFEST (DIR/manifest_<world>.json) describes, in place")  # fmt: skip
    a = p.parse_args(argv)
    if a.from_manifest is not None:
        stats = regenerate_from_manifest(a.from_manifest)
    else:
        if a.out is None or a.frames is None or a.seed is None:
            p.error("--out, --frames and --seed are required (or --from-manifest)")
        stats = generate_dataset(a.out, a.frames, a.seed, GeneratorConfig(scale=a.scale), world=a.world)
    print(format_statistics(stats))


if __name__ == "__main__":
    main()
