"""Readers for Virtual KITTI 1.3.1 and Virtual KITTI 2 (and the synthetic data written in the 1.3.1 layout).

Virtual KITTI 1.3.1 layout under ``root``::

    vkitti_1.3.1_depthgt/<world>/<variation>/<frame:05d>.png   16-bit PNG, planar depth in cm, 65535 = sky
    vkitti_1.3.1_motgt/<world>_<variation>.txt                 space-separated, header line, one row per object
    vkitti_1.3.1_extrinsicsgt/<world>_<variation>.txt          header line, per frame: frame and the 4x4 row-major
                                                               world->camera matrix (read with ground_up_axis)

Virtual KITTI 2 layout under ``root`` (the depth and text-GT archives extracted into one folder)::

    <Scene>/<variation>/frames/depth/Camera_<c>/depth_<frame:05d>.png
    <Scene>/<variation>/{bbox,pose,info,intrinsic}.txt

Depth is returned in metres with ``+inf`` for sky; boxes are converted from KITTI camera boxes
(bottom centre, ``rotation_y``) to ego boxes by :func:`lc_active.geometry.frames.kitti_to_ego_boxes`.
"""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path

import numpy as np
import torch
from PIL import Image
from torch.utils.data import Dataset

from lc_active.data.check import CheckStats, check_files, manifest_checksums
from lc_active.data.scene import KITTI_CLASSES, Scene
from lc_active.errors import CorruptDataError, DataNotFoundError
from lc_active.geometry.camera import PinholeCamera
from lc_active.geometry.frames import kitti_to_ego_boxes

__all__ = [
    "VKITTI_CAMERA",
    "VKITTI_TRAIN_WORLDS",
    "VKITTI_TEST_WORLDS",
    "VKITTI_VARIATIONS",
    "VKITTI2_CAMERA",
    "MOT_COLUMNS",
    "SKY_CM",
    "VKittiDataset",
    "VKitti2Dataset",
    "read_depth_png_cm",
    "write_depth_png_cm",
    "occlusion_level",
    "EXTRINSICS_COLUMNS",
    "extrinsics_path",
    "ground_plane_from_extrinsics",
]

#: The camera of the official code: hfov 81.1635°, 1242x375 -> fx = fy = 725, cx = 621, cy = 187.5
#: (pixel centres at i + 0.5; equivalent to the README's cx = 620.5, cy = 187 with centres at i).
VKITTI_CAMERA = PinholeCamera.from_hfov(1242, 375, 81.16352842604304)
#: Virtual KITTI 2 README intrinsics (fx = fy = 725.0087, cx = 620.5, cy = 187 with centres at i).
VKITTI2_CAMERA = PinholeCamera(1242, 375, 725.0087, 725.0087, 621.0, 187.5)
VKITTI_TRAIN_WORLDS = ("0001", "0006", "0018", "0020")
VKITTI_TEST_WORLDS = ("0002",)
#: The variations used by the paper's splits (the weather variations are never used).
VKITTI_VARIATIONS = ("clone", "15-deg-left", "15-deg-right", "30-deg-left", "30-deg-right")
#: Header of the VKITTI 1.3.1 MOT ground-truth file.
MOT_COLUMNS = (
    "frame tid label truncated occluded alpha l t r b w3d h3d l3d x3d y3d z3d ry rx rz "
    "truncr occupr orig_label moving model color"
).split()
_MOT_USED = ("frame", "label", "occluded", "alpha", "l", "t", "r", "b", "w3d", "h3d", "l3d", "x3d", "y3d", "z3d", "ry", "truncr")
#: Depth value (cm) that encodes "no surface" in VKITTI depth PNGs (far plane 655.35 m).
SKY_CM = 65535

_WHERE = (
    "point DATADIR (or paths.data_dir=DIR) at the folder that holds {folder}/, or use the built-in synthetic "
    "data instead (+experiment=synthetic_3curtains, generated on first use; or "
    "`python -m lc_active.data.synthetic --out DIR --frames N --seed S`)"
)
_HOW_TO_GET_VKITTI = (
    "download Virtual KITTI 1.3.1 (vkitti_1.3.1_depthgt.tar and vkitti_1.3.1_motgt.tar.gz from "
    "https://europe.naverlabs.com/research/computer-vision/proxy-virtual-worlds/) and extract both there, "
    "or " + _WHERE.format(folder="vkitti")
)
_HOW_TO_GET_VKITTI2 = (
    "download Virtual KITTI 2 (vkitti_2.0.3_depth.tar and vkitti_2.0.3_textgt.tar.gz from "
    "https://europe.naverlabs.com/research/computer-vision/proxy-virtual-worlds/) and extract both there, "
    "or " + _WHERE.format(folder="vkitti2")
)


def occlusion_level(occupancy: torch.Tensor, thresholds: tuple[float, float] = (0.8, 0.4)) -> torch.Tensor:
    """KITTI occlusion level (M,) int64 from the occupancy ratio (M,) (fraction of the object's pixels not hidden).

    0 (fully visible) if ``occupancy >= thresholds[0]``, 1 (partly) if ``>= thresholds[1]``, else 2 (largely).
    """
    return 2 - (occupancy >= thresholds[1]).long() - (occupancy >= thresholds[0]).long()


def read_depth_png_cm(path: Path, camera: PinholeCamera) -> torch.Tensor:
    """Read a 16-bit depth PNG in centimetres -> (H, W) float32 metres, ``+inf`` where the value is 65535.

    Raises ``FileNotFoundError`` / ``ValueError`` naming the file if it is missing, unreadable, not
    single-channel or of a size that disagrees with ``camera``.
    """
    array = _load_png(path)
    if array.ndim != 2:
        raise CorruptDataError(f"{path}: expected a single-channel 16-bit depth PNG, got shape {array.shape}")
    camera.check_image(*array.shape, what=f"depth map {path}")
    cm = array.astype(np.float32)  # old Pillow returns mode "I" (int32) for 16-bit PNGs: cast, don't assume uint16
    depth = cm / 100.0
    depth[array == SKY_CM] = np.inf
    return torch.from_numpy(depth)


def write_depth_png_cm(path: Path, depth: torch.Tensor) -> None:
    """Write (H, W) planar depth in metres as a 16-bit PNG in cm; ``+inf`` (and >= 655.35 m) -> 65535."""
    cm = torch.round(depth.double() * 100.0).clamp(0, SKY_CM)
    cm[~torch.isfinite(depth)] = SKY_CM
    path.parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(cm.numpy().astype(np.uint16)).save(path)


#: Header of the VKITTI 1.3.1 extrinsics file: the frame, then the world->camera matrix row by row.
EXTRINSICS_COLUMNS = ("frame", "r1,1", "r1,2", "r1,3", "t1", "r2,1", "r2,2", "r2,3", "t2", "r3,1", "r3,2", "r3,3", "t3",
                      "0", "0", "0", "1")  # fmt: skip
_AXES = {"x": 0, "y": 1, "z": 2}


def extrinsics_path(root: Path, world: str, variation: str) -> Path:
    """``<root>/vkitti_1.3.1_extrinsicsgt/<world>_<variation>.txt``."""
    return Path(root) / "vkitti_1.3.1_extrinsicsgt" / f"{world}_{variation}.txt"


def ground_plane_from_extrinsics(world_to_camera: torch.Tensor, up_axis: str = "z") -> torch.Tensor:
    """The camera-frame plane (4,) ``(n, d)`` of the world's ground ``world[up] = 0`` (``n``: the world's up
    axis in camera coordinates), from a (4, 4) world->camera matrix; ``up_axis`` ``"x" | "y" | "z"``, or
    ``"-y"`` etc. when the world's up is that axis's negative. A camera point ``p`` is ``n . p + d`` above it."""
    sign, axis = (-1.0, up_axis[1:]) if up_axis.startswith("-") else (1.0, up_axis)
    if axis not in _AXES:
        raise ValueError(f"ground_up_axis must be one of x, y, z, -x, -y, -z, got {up_axis!r}")
    m = world_to_camera.double()
    n = sign * m[:3, _AXES[axis]]  # the world's up direction in camera coordinates
    return torch.cat((n, -(n @ m[:3, 3]).reshape(1))).float()


def _read_ground_planes(path: Path, up_axis: str) -> dict[int, torch.Tensor]:
    """Per frame the camera-frame ground plane (4,) of an extrinsics file (:func:`ground_plane_from_extrinsics`)."""
    if not path.is_file():
        raise DataNotFoundError(f"missing extrinsics file {path} (the per-frame camera poses, needed for the ground plane); "
                                "for the synthetic data the next training or evaluation run writes it")  # fmt: skip
    lines = [line.split() for line in path.read_text().splitlines()]
    if not lines or len(lines[0]) != len(EXTRINSICS_COLUMNS):
        raise CorruptDataError(f"{path}: expected a header of {len(EXTRINSICS_COLUMNS)} columns ({' '.join(EXTRINSICS_COLUMNS)})")
    planes = {}
    for n, fields in enumerate(lines[1:], start=2):
        if not fields:
            continue
        if len(fields) != len(EXTRINSICS_COLUMNS):
            raise CorruptDataError(f"{path}:{n}: row has {len(fields)} columns, expected {len(EXTRINSICS_COLUMNS)}")
        values = [_float(fields, i, f"{path}:{n}") for i in range(len(fields))]
        m = torch.tensor(values[1:], dtype=torch.float64).reshape(4, 4)
        rot = m[:3, :3]
        if not torch.allclose(rot @ rot.T, torch.eye(3, dtype=torch.float64), atol=1e-4):
            raise CorruptDataError(f"{path}:{n}: the rotation part of the world->camera matrix is not orthonormal")
        planes[int(values[0])] = ground_plane_from_extrinsics(m, up_axis)
    return planes


def _load_png(path: Path) -> np.ndarray:
    """Decode a PNG fully, turning a missing or truncated file into an error that names it."""
    path = Path(path)
    if not path.is_file():
        raise DataNotFoundError(f"missing image file {path}")
    try:
        with Image.open(path) as im:
            im.load()
            return np.array(im)
    except (OSError, SyntaxError, ValueError) as e:
        raise CorruptDataError(f"cannot decode image {path} (truncated or corrupt file?): {e}") from e


def _read_table(path: Path, required: tuple[str, ...]) -> tuple[dict[str, int], list[tuple[int, list[str]]]]:
    """A space-separated text table with a header line -> (column index by name, [(line number, fields)]).

    Every row must have as many fields as the header; every ``required`` column must exist.
    """
    if not path.is_file():
        raise DataNotFoundError(f"missing label file {path}")
    lines = path.read_text().splitlines()
    if not lines:
        raise CorruptDataError(f"{path}: empty label file (expected a header line)")
    header = lines[0].split()
    missing = [c for c in required if c not in header]
    if missing:
        raise CorruptDataError(f"{path}: header lacks the columns {missing} (header: {' '.join(header)})")
    rows = []
    for n, line in enumerate(lines[1:], start=2):
        fields = line.split()
        if not fields:
            continue  # blank line (e.g. a trailing newline)
        if len(fields) != len(header):
            raise CorruptDataError(f"{path}:{n}: row has {len(fields)} columns, the header has {len(header)}")
        rows.append((n, fields))
    return {c: i for i, c in enumerate(header)}, rows


def _check_class(name: str, where: str) -> str:
    if name not in KITTI_CLASSES:
        raise CorruptDataError(f"{where}: unknown class {name!r} (known: {', '.join(sorted(KITTI_CLASSES))})")
    return name


def _float(fields: list[str], i: int, where: str) -> float:
    try:
        return float(fields[i])
    except ValueError as e:
        raise CorruptDataError(f"{where}: column {i + 1} is not a number: {fields[i]!r}") from e


class _Labels:
    """Objects of one frame as tensors (ego boxes etc.), see :class:`Scene`."""

    def __init__(self, names, location, hwl, ry, bbox, truncr, occluded, alpha):
        self.names = names
        m = len(names)
        self.boxes = kitti_to_ego_boxes(
            torch.tensor(location, dtype=torch.float64).reshape(m, 3),
            torch.tensor(hwl, dtype=torch.float64).reshape(m, 3),
            torch.tensor(ry, dtype=torch.float64).reshape(m),
        ).float()
        self.bbox2d = torch.tensor(bbox, dtype=torch.float32).reshape(m, 4)
        self.truncated = torch.tensor(truncr, dtype=torch.float32).reshape(m).clamp(0, 1)
        self.occluded = torch.as_tensor(occluded, dtype=torch.int64).reshape(m)
        self.alpha = torch.tensor(alpha, dtype=torch.float32).reshape(m)

    def scene(self, depth: torch.Tensor, camera: PinholeCamera, frame_id: str, image_scale: float = 1.0,
              ground: torch.Tensor | None = None) -> Scene:  # fmt: skip
        """The :class:`Scene` of these objects with their depth map (``image_scale``, ``ground``: see :class:`Scene`)."""
        return Scene(
            depth=depth, camera=camera, boxes=self.boxes, names=list(self.names), bbox2d=self.bbox2d,
            truncated=self.truncated, occluded=self.occluded, alpha=self.alpha, frame_id=frame_id,
            image_scale=image_scale, ground=ground,
        )


def _empty_labels() -> _Labels:
    return _Labels([], [], [], [], [], [], [], [])


def _check_root(root: Path, marker: Path, how: str, what: str) -> None:
    if not root.is_dir():
        raise DataNotFoundError(f"{what} root {root.absolute()} does not exist: {how}")
    if not marker.is_dir():
        raise DataNotFoundError(f"{what} root {root.absolute()} has no {marker.name}/ folder: {how}")


class VKittiDataset(Dataset):
    """Virtual KITTI 1.3.1 frames (and the synthetic data, which is written in this layout).

    Args:
        root: folder holding ``vkitti_1.3.1_depthgt/`` and ``vkitti_1.3.1_motgt/``.
        worlds: world names, e.g. the paper's train split ``("0001", "0006", "0018", "0020")``, test ``("0002",)``.
        variations: variation names (default: clone and the ±15°/±30° rotations, as in the paper's splits).
        scale: image scale of the data relative to 1242x375 (1.0 for real VKITTI); the camera is
            ``VKITTI_CAMERA.scaled(scale)`` and every depth map must have that size. Scenes carry it as
            ``image_scale``, so the evaluation judges 2D box heights at the native 1242x375.
        max_frames: keep only the first ``max_frames`` frames of the (world, variation)-ordered index.
        ground_up_axis: ``None`` (scenes carry no ground plane) or the up axis of the world frame of
            ``vkitti_1.3.1_extrinsicsgt`` whose plane ``world[up] = 0`` is the ground under the vehicle: every
            scene then carries it (:attr:`Scene.ground`). The synthetic data writes its extrinsics in its level
            frame at the ego's foot (``"z"``); for real Virtual KITTI the world frame's axes and ground height
            were not checked here (``docs/streets.md``).

    Yields :class:`Scene` with ``frame_id = "<world>/<variation>/<frame:05d>"``; DontCare rows are kept.
    """

    def __init__(
        self,
        root: str | Path,
        worlds: tuple[str, ...] | list[str] = VKITTI_TRAIN_WORLDS,
        variations: tuple[str, ...] | list[str] = VKITTI_VARIATIONS,
        scale: float = 1.0,
        max_frames: int | None = None,
        ground_up_axis: str | None = None,
    ) -> None:
        self.root = Path(root)
        self.scale = float(scale)
        self.ground_up_axis = ground_up_axis
        self.camera = VKITTI_CAMERA if scale == 1.0 else VKITTI_CAMERA.scaled(scale)
        depth_dir = self.root / "vkitti_1.3.1_depthgt"
        _check_root(self.root, depth_dir, _HOW_TO_GET_VKITTI, "Virtual KITTI")
        self.items: list[tuple[str, Path, _Labels]] = []
        self.ground: dict[str, torch.Tensor] = {}  # frame id -> camera-frame ground plane (4,)
        for world in worlds:
            for variation in variations:
                video = depth_dir / str(world) / variation
                if not video.is_dir():
                    raise DataNotFoundError(f"missing depth folder {video.absolute()} (world {world}, variation {variation}): {_HOW_TO_GET_VKITTI}")
                pngs = sorted(video.glob("*.png"))
                if not pngs:
                    raise DataNotFoundError(f"depth folder {video.absolute()} holds no PNG files: {_HOW_TO_GET_VKITTI}")
                labels = self._read_mot(self.root / "vkitti_1.3.1_motgt" / f"{world}_{variation}.txt")
                poses = extrinsics_path(self.root, world, variation)
                planes = None if ground_up_axis is None else _read_ground_planes(poses, ground_up_axis)
                for png in pngs:
                    frame = int(png.stem)
                    fid = f"{world}/{variation}/{frame:05d}"
                    if planes is not None:
                        if frame not in planes:
                            raise CorruptDataError(f"{poses}: no pose for frame {frame}")
                        self.ground[fid] = planes[frame]
                    self.items.append((fid, png, labels.get(frame, _empty_labels())))
        if max_frames is not None:
            self.items = self.items[:max_frames]

    @staticmethod
    def _read_mot(path: Path) -> dict[int, _Labels]:
        col, rows = _read_table(path, _MOT_USED)
        per_frame: dict[int, list] = defaultdict(list)
        for n, f in rows:
            where = f"{path}:{n}"
            per_frame[int(_float(f, col["frame"], where))].append(
                (
                    _check_class(f[col["label"]], where),
                    [_float(f, col[c], where) for c in ("x3d", "y3d", "z3d")],
                    [_float(f, col[c], where) for c in ("h3d", "w3d", "l3d")],
                    _float(f, col["ry"], where),
                    [_float(f, col[c], where) for c in ("l", "t", "r", "b")],
                    _float(f, col["truncr"], where),
                    int(_float(f, col["occluded"], where)),
                    _float(f, col["alpha"], where),
                )
            )
        return {frame: _Labels(*map(list, zip(*objs))) for frame, objs in per_frame.items()}

    def check_files(self) -> CheckStats:
        """The dataset check on start (:mod:`lc_active.data.check`): every depth PNG this dataset reads is
        hashed against its split's manifest (synthetic data) or decoded once (cached by size and mtime).

        Raises ``CorruptDataError`` naming the bad files and the command that regenerates them (synthetic
        splits) or the archive to re-extract them from (real Virtual KITTI).
        """
        videos = sorted({tuple(fid.split("/")[:2]) for fid, _, _ in self.items})
        manifests = sorted({self.root / f"manifest_{world}.json" for world, _ in videos})
        manifests = [m for m in manifests if m.is_file()]
        checksums: dict[str, str] = {}
        for m in manifests:
            checksums.update(manifest_checksums(m) or {})
        labels = [self.root / "vkitti_1.3.1_motgt" / f"{w}_{v}.txt" for w, v in videos]
        if self.ground_up_axis is not None:
            labels += [extrinsics_path(self.root, w, v) for w, v in videos]
        files = [png for _, png, _ in self.items] + [p for p in labels if p.relative_to(self.root).as_posix() in checksums]
        if manifests:  # made by lc_active.data.synthetic
            fix = "Regenerate them with " + " && ".join(f"`python -m lc_active.data.synthetic --from-manifest {m.absolute()}`" for m in manifests)
        else:
            fix = (f"Re-extract them from vkitti_1.3.1_depthgt.tar (and vkitti_1.3.1_motgt.tar.gz) into {self.root.absolute()}, "
                   "or download the archives again")  # fmt: skip
        return check_files(self.root, files, lambda p: read_depth_png_cm(p, self.camera), checksums=checksums, fix=fix,
                           tag=f"vkitti1 depth {self.camera.height}x{self.camera.width}", what="Virtual KITTI data")  # fmt: skip

    def __len__(self) -> int:
        return len(self.items)

    def __getitem__(self, index: int) -> Scene:
        frame_id, png, lab = self.items[index]
        return lab.scene(read_depth_png_cm(png, self.camera), self.camera, frame_id, self.scale, self.ground.get(frame_id))


class VKitti2Dataset(Dataset):
    """Virtual KITTI 2 frames of one camera.

    Args:
        root: folder holding ``Scene01/``, ``Scene02/``, ... with ``frames/depth`` and the text GT.
        scenes: scene names (paper-equivalent train split ``("Scene01", "Scene06", "Scene18", "Scene20")``,
            test ``("Scene02",)``).
        variations: variation names.
        camera_id: 0 (left) or 1 (right) stereo camera.
        max_frames: keep only the first ``max_frames`` frames.

    Intrinsics come from each video's ``intrinsic.txt`` (``cx + 0.5``, ``cy + 0.5``: the file puts pixel
    centres at integers). Names come from ``info.txt`` (joined on trackID), 2D boxes / truncation /
    occupancy from ``bbox.txt``, 3D boxes from ``pose.txt`` (camera-space location taken as the bottom
    centre, as in VKITTI 1). The occlusion level is derived from the occupancy ratio (:func:`occlusion_level`).
    """

    _BBOX = ("frame", "cameraID", "trackID", "left", "right", "top", "bottom", "truncation_ratio", "occupancy_ratio")
    _POSE = (
        "frame", "cameraID", "trackID", "alpha", "width", "height", "length",
        "camera_space_X", "camera_space_Y", "camera_space_Z", "rotation_camera_space_y",
    )  # fmt: skip
    _INTR = ("frame", "cameraID", "K[0,0]", "K[1,1]", "K[0,2]", "K[1,2]")

    def __init__(
        self,
        root: str | Path,
        scenes: tuple[str, ...] | list[str] = ("Scene01", "Scene06", "Scene18", "Scene20"),
        variations: tuple[str, ...] | list[str] = VKITTI_VARIATIONS,
        camera_id: int = 0,
        max_frames: int | None = None,
    ) -> None:
        self.root = Path(root)
        if not self.root.is_dir():
            raise DataNotFoundError(f"Virtual KITTI 2 root {self.root.absolute()} does not exist: {_HOW_TO_GET_VKITTI2}")
        self.items: list[tuple[str, Path, PinholeCamera, _Labels]] = []
        for scene in scenes:
            for variation in variations:
                video = self.root / scene / variation
                depth_dir = video / "frames" / "depth" / f"Camera_{camera_id}"
                if not depth_dir.is_dir():
                    raise DataNotFoundError(f"missing depth folder {depth_dir.absolute()}: {_HOW_TO_GET_VKITTI2}")
                pngs = sorted(depth_dir.glob("depth_*.png"))
                if not pngs:
                    raise DataNotFoundError(f"depth folder {depth_dir.absolute()} holds no depth_*.png files: {_HOW_TO_GET_VKITTI2}")
                cameras = self._read_intrinsics(video / "intrinsic.txt", camera_id)
                labels = self._read_labels(video, camera_id)
                for png in pngs:
                    frame = int(png.stem.split("_")[-1])
                    if frame not in cameras:
                        raise CorruptDataError(f"{video / 'intrinsic.txt'}: no intrinsics for frame {frame} camera {camera_id}")
                    fid = f"{scene}/{variation}/Camera_{camera_id}/{frame:05d}"
                    self.items.append((fid, png, cameras[frame], labels.get(frame, _empty_labels())))
        if max_frames is not None:
            self.items = self.items[:max_frames]

    def _read_intrinsics(self, path: Path, camera_id: int) -> dict[int, PinholeCamera]:
        col, rows = _read_table(path, self._INTR)
        cams = {}
        for n, f in rows:
            where = f"{path}:{n}"
            if int(_float(f, col["cameraID"], where)) != camera_id:
                continue
            fx, fy, cx, cy = (_float(f, col[c], where) for c in self._INTR[2:])
            cams[int(_float(f, col["frame"], where))] = PinholeCamera(1242, 375, fx, fy, cx + 0.5, cy + 0.5)
        return cams

    def _read_labels(self, video: Path, camera_id: int) -> dict[int, _Labels]:
        info = video / "info.txt"
        icol, irows = _read_table(info, ("trackID", "label"))
        names = {int(_float(f, icol["trackID"], f"{info}:{n}")): _check_class(f[icol["label"]], f"{info}:{n}") for n, f in irows}
        pose_path, bbox_path = video / "pose.txt", video / "bbox.txt"
        pcol, prows = _read_table(pose_path, self._POSE)
        bcol, brows = _read_table(bbox_path, self._BBOX)
        boxes2d = {}
        for n, f in brows:
            where = f"{bbox_path}:{n}"
            key = tuple(int(_float(f, bcol[c], where)) for c in ("frame", "cameraID", "trackID"))
            boxes2d[key] = (
                [_float(f, bcol[c], where) for c in ("left", "top", "right", "bottom")],
                _float(f, bcol["truncation_ratio"], where),
                _float(f, bcol["occupancy_ratio"], where),
            )
        per_frame: dict[int, list] = defaultdict(list)
        for n, f in prows:
            where = f"{pose_path}:{n}"
            frame, cam, tid = (int(_float(f, pcol[c], where)) for c in ("frame", "cameraID", "trackID"))
            if cam != camera_id:
                continue
            if tid not in names:
                raise CorruptDataError(f"{where}: trackID {tid} is not listed in {info}")
            if (frame, cam, tid) not in boxes2d:
                raise CorruptDataError(f"{where}: no row for frame {frame} camera {cam} track {tid} in {bbox_path}")
            bbox, truncr, occupr = boxes2d[(frame, cam, tid)]
            per_frame[frame].append(
                (
                    names[tid],
                    [_float(f, pcol[c], where) for c in ("camera_space_X", "camera_space_Y", "camera_space_Z")],
                    [_float(f, pcol[c], where) for c in ("height", "width", "length")],
                    _float(f, pcol["rotation_camera_space_y"], where),
                    bbox,
                    truncr,
                    int(occlusion_level(torch.tensor([occupr]))[0]),
                    _float(f, pcol["alpha"], where),
                )
            )
        return {frame: _Labels(*map(list, zip(*objs))) for frame, objs in per_frame.items()}

    def check_files(self) -> CheckStats:
        """The dataset check on start: every depth PNG this dataset reads is decoded once (cached by size
        and mtime); raises ``CorruptDataError`` naming the bad files (see :mod:`lc_active.data.check`)."""
        cams = {png: cam for _, png, cam, _ in self.items}
        return check_files(self.root, list(cams), lambda p: read_depth_png_cm(p, cams[p]), tag="vkitti2 depth",
                           fix=f"Re-extract them from vkitti_2.0.3_depth.tar into {self.root.absolute()}, or download it again",
                           what="Virtual KITTI 2 data")  # fmt: skip

    def __len__(self) -> int:
        return len(self.items)

    def __getitem__(self, index: int) -> Scene:
        frame_id, png, camera, lab = self.items[index]
        return lab.scene(read_depth_png_cm(png, camera), camera, frame_id)

