"""Virtual KITTI 1.3.1 and 2 readers on tiny fixtures written in the real formats from known geometry.

Geometry of the fixture: the VKITTI camera 1.65 m above a flat ground, sky above the horizon, and the
rear face of a car (ego box below) seen as a fronto-parallel plane at 12 m.
"""

import math

import numpy as np
import pytest
import torch
from PIL import Image

from lc_active.data.scene import collate_scenes
from lc_active.data.vkitti import (
    MOT_COLUMNS,
    VKITTI_CAMERA,
    VKitti2Dataset,
    VKittiDataset,
    occlusion_level,
    write_depth_png_cm,
)
from lc_active.geometry.camera import PinholeCamera
from lc_active.geometry.frames import cam_to_ego, ego_to_kitti_boxes

CAR = torch.tensor([[14.0, 0.5, -1.65 + 0.75, 4.0, 1.8, 1.5, 0.0]], dtype=torch.float64)  # rear face at x = 12 m
VAN = torch.tensor([[30.0, -4.0, -1.65 + 1.1, 5.0, 2.0, 2.2, 0.4]], dtype=torch.float64)


def scene_depth(camera, car=CAR):
    """Analytic planar depth (H, W): ground plane, sky, and the car's rear face as a plane at x_ego = 12 m."""
    rays = camera.pixel_rays(dtype=torch.float64)
    depth = torch.where(rays[..., 1] > 0, 1.65 / rays[..., 1], torch.full_like(rays[..., 1], math.inf))
    x, y, z, l, w, h, _ = car[0].tolist()
    face = x - l / 2
    pts = rays * face  # points on the plane z_cam = face
    ego = cam_to_ego(pts)
    on_face = ((ego[..., 1] - y).abs() < w / 2) & ((ego[..., 2] - z).abs() < h / 2)
    depth[on_face] = face
    return depth.float(), on_face


def mot_row(frame, tid, label, box, occluded=0, truncr=0.0, bbox=(600, 170, 700, 240)):
    loc, hwl, ry = ego_to_kitti_boxes(box)
    h, w, l = hwl[0].tolist()
    x, y, z = loc[0].tolist()
    alpha = float(ry[0]) - math.atan2(x, z)
    vals = dict(frame=frame, tid=tid, label=label, truncated=0, occluded=occluded, alpha=alpha, l=bbox[0], t=bbox[1],
                r=bbox[2], b=bbox[3], w3d=w, h3d=h, l3d=l, x3d=x, y3d=y, z3d=z, ry=float(ry[0]), rx=0, rz=0,
                truncr=truncr, occupr=1.0, orig_label=label, moving=0, model="Hatchback", color="Red")  # fmt: skip
    return " ".join(str(vals[c]) for c in MOT_COLUMNS)


def write_vkitti1(root, world="0001", variation="clone", frames=2, camera=VKITTI_CAMERA, rows=None):
    depth, _ = scene_depth(camera)
    for i in range(frames):
        write_depth_png_cm(root / "vkitti_1.3.1_depthgt" / world / variation / f"{i:05d}.png", depth)
    if rows is None:
        rows = [mot_row(0, 0, "Car", CAR), mot_row(0, 1, "DontCare", VAN, occluded=2, truncr=0.3), mot_row(1, 0, "Van", VAN)]
    mot = root / "vkitti_1.3.1_motgt" / f"{world}_{variation}.txt"
    mot.parent.mkdir(parents=True, exist_ok=True)
    mot.write_text(" ".join(MOT_COLUMNS) + "\n" + "\n".join(rows) + "\n")
    return depth


def test_vkitti1_reads_depth_intrinsics_and_ego_boxes(tmp_path):
    expected = write_vkitti1(tmp_path)
    ds = VKittiDataset(tmp_path, worlds=["0001"], variations=["clone"])
    assert len(ds) == 2
    s = ds[0]
    assert (s.camera.fx, s.camera.fy, s.camera.cx, s.camera.cy) == (725.0, 725.0, 621.0, 187.5)
    assert s.depth.dtype == torch.float32 and s.depth.shape == (375, 1242)
    sky = torch.isinf(expected) | (expected > 655.34)
    assert torch.isinf(s.depth[sky]).all()
    assert (s.depth[~sky] - expected[~sky]).abs().max() <= 0.005 + 1e-4  # 1 cm quantisation
    assert s.names == ["Car", "DontCare"]
    torch.testing.assert_close(s.boxes[0], CAR[0].float(), atol=1e-5, rtol=0)
    torch.testing.assert_close(s.boxes[1], VAN[0].float(), atol=1e-5, rtol=0)
    assert s.occluded.tolist() == [0, 2] and s.truncated.tolist() == pytest.approx([0.0, 0.3])
    torch.testing.assert_close(s.bbox2d[0], torch.tensor([600.0, 170, 700, 240]))
    assert ds[1].names == ["Van"] and s.frame_id == "0001/clone/00000"
    batch = collate_scenes([ds[0], ds[1]])
    assert batch.depth.shape == (2, 375, 1242) and len(batch) == 2


def test_vkitti1_face_pixels_backproject_into_the_car_box(tmp_path):
    _, on_face = scene_depth(VKITTI_CAMERA)
    write_vkitti1(tmp_path)
    s = VKittiDataset(tmp_path, worlds=["0001"], variations=["clone"])[0]
    pts = cam_to_ego(s.camera.backproject(s.depth)[on_face])
    x, y, z, l, w, h, _ = s.boxes[0].tolist()
    assert on_face.sum() > 1000
    assert ((pts[:, 0] - x).abs() <= l / 2 + 0.01).all()
    assert ((pts[:, 1] - y).abs() <= w / 2 + 0.01).all() and ((pts[:, 2] - z).abs() <= h / 2 + 0.01).all()


def test_vkitti1_scaled_camera(tmp_path):
    cam = VKITTI_CAMERA.scaled(0.25)
    write_vkitti1(tmp_path, camera=cam, frames=1)
    s = VKittiDataset(tmp_path, worlds=["0001"], variations=["clone"], scale=0.25)[0]
    assert s.camera == cam and s.depth.shape == (cam.height, cam.width)
    with pytest.raises(ValueError, match="00000.png"):
        VKittiDataset(tmp_path, worlds=["0001"], variations=["clone"])[0]  # size disagrees with the intrinsics


def test_vkitti1_missing_root_says_how_to_get_data(tmp_path):
    with pytest.raises(FileNotFoundError, match="synthetic"):
        VKittiDataset(tmp_path / "nope")
    with pytest.raises(FileNotFoundError, match="0006"):
        write_vkitti1(tmp_path, frames=1)
        VKittiDataset(tmp_path, worlds=["0001", "0006"], variations=["clone"])


def test_vkitti1_missing_and_truncated_png(tmp_path):
    write_vkitti1(tmp_path)
    ds = VKittiDataset(tmp_path, worlds=["0001"], variations=["clone"])
    png = tmp_path / "vkitti_1.3.1_depthgt/0001/clone/00001.png"
    data = png.read_bytes()
    png.write_bytes(data[: len(data) // 2])
    with pytest.raises(ValueError, match="00001.png"):
        ds[1]
    png.unlink()
    with pytest.raises(FileNotFoundError, match="00001.png"):
        ds[1]


def test_vkitti1_bad_label_rows(tmp_path):
    write_vkitti1(tmp_path, rows=[mot_row(0, 0, "Car", CAR) + " extra"])
    with pytest.raises(ValueError, match=r"0001_clone.txt:2: row has 26 columns"):
        VKittiDataset(tmp_path, worlds=["0001"], variations=["clone"])
    write_vkitti1(tmp_path, rows=[mot_row(0, 0, "Spaceship", CAR)])
    with pytest.raises(ValueError, match=r"0001_clone.txt:2: unknown class 'Spaceship'"):
        VKittiDataset(tmp_path, worlds=["0001"], variations=["clone"])


# ----------------------------------------------------------------------------------------------- VKITTI 2


def write_vkitti2(root, scene="Scene01", variation="clone"):
    video = root / scene / variation
    cam = PinholeCamera(1242, 375, 725.0087, 725.0087, 621.0, 187.5)
    depth, _ = scene_depth(cam)
    for i in range(2):
        write_depth_png_cm(video / "frames/depth/Camera_0" / f"depth_{i:05d}.png", depth)
    # intrinsics in the file's convention (pixel centres at integers): cx_file = cx - 0.5
    (video / "intrinsic.txt").write_text(
        "frame cameraID K[0,0] K[1,1] K[0,2] K[1,2]\n"
        + "".join(f"{i} {c} {cam.fx} {cam.fy} {cam.cx - 0.5} {cam.cy - 0.5}\n" for i in range(2) for c in (0, 1))
    )
    (video / "info.txt").write_text("trackID label model color\n0 Car Hatchback Red\n1 Van Van White\n")
    pose = ["frame cameraID trackID alpha width height length world_space_X world_space_Y world_space_Z "
            "rotation_world_space_y rotation_world_space_x rotation_world_space_z camera_space_X camera_space_Y "
            "camera_space_Z rotation_camera_space_y rotation_camera_space_x rotation_camera_space_z"]  # fmt: skip
    bbox = ["frame cameraID trackID left right top bottom number_pixels truncation_ratio occupancy_ratio isMoving"]
    for tid, box in ((0, CAR), (1, VAN)):
        loc, hwl, ry = ego_to_kitti_boxes(box)
        h, w, l = hwl[0].tolist()
        x, y, z = loc[0].tolist()
        pose.append(f"0 0 {tid} 0.1 {w} {h} {l} 0 0 0 0 0 0 {x} {y} {z} {float(ry[0])} 0 0")
        pose.append(f"0 1 {tid} 0.1 {w} {h} {l} 0 0 0 0 0 0 {x - 0.53} {y} {z} {float(ry[0])} 0 0")
    bbox.append("0 0 0 300 350 80 120 1500 0.0 0.9 0")
    bbox.append("0 0 1 10 40 90 100 300 0.2 0.5 1")
    bbox += ["0 1 0 290 340 80 120 1500 0.0 0.9 0", "0 1 1 5 35 90 100 300 0.2 0.5 1"]
    (video / "pose.txt").write_text("\n".join(pose) + "\n")
    (video / "bbox.txt").write_text("\n".join(bbox) + "\n")
    return cam, depth


def test_vkitti2_reads_renamed_layout_and_text_files(tmp_path):
    cam, expected = write_vkitti2(tmp_path)
    ds = VKitti2Dataset(tmp_path, scenes=["Scene01"], variations=["clone"])
    assert len(ds) == 2
    s = ds[0]
    assert s.camera == cam
    finite = torch.isfinite(expected) & (expected < 655)
    assert (s.depth[finite] - expected[finite]).abs().max() <= 0.0051
    assert s.names == ["Car", "Van"]
    torch.testing.assert_close(s.boxes, torch.cat((CAR, VAN)).float(), atol=1e-5, rtol=0)
    torch.testing.assert_close(s.bbox2d[0], torch.tensor([300.0, 80, 350, 120]))  # file order is left right top bottom
    assert s.occluded.tolist() == [0, 1] and s.truncated.tolist() == pytest.approx([0.0, 0.2])
    assert ds[1].names == []


def test_vkitti2_errors(tmp_path):
    with pytest.raises(FileNotFoundError, match="Virtual KITTI 2"):
        VKitti2Dataset(tmp_path / "none")
    write_vkitti2(tmp_path)
    info = tmp_path / "Scene01/clone/info.txt"
    info.write_text("trackID label model color\n0 Car Hatchback Red\n1 Zeppelin Van White\n")
    with pytest.raises(ValueError, match=r"info.txt:3: unknown class 'Zeppelin'"):
        VKitti2Dataset(tmp_path, scenes=["Scene01"], variations=["clone"])


def test_occlusion_level_thresholds():
    assert occlusion_level(torch.tensor([1.0, 0.8, 0.79, 0.4, 0.39, 0.0])).tolist() == [0, 0, 1, 1, 2, 2]


def test_depth_png_encoding(tmp_path):
    d = torch.tensor([[0.0, 1.234, 655.34], [math.inf, 700.0, 12.004]])
    write_depth_png_cm(tmp_path / "d.png", d)
    raw = np.array(Image.open(tmp_path / "d.png"))
    assert raw.tolist() == [[0, 123, 65534], [65535, 65535, 1200]]
