"""SYNTHIA-AL reader on a tiny fixture: RGBA-encoded depth from known geometry and KITTI labels."""

import math

import numpy as np
import pytest
import torch
from PIL import Image

from lc_active.data.synthia import SYNTHIA_CAMERA, SynthiaDataset, encode_synthia_depth, read_synthia_depth
from lc_active.geometry.frames import ego_to_kitti_boxes

CAR = torch.tensor([[20.0, 2.0, -1.65 + 0.8, 4.4, 1.8, 1.6, 0.3]], dtype=torch.float64)
SEQ = "train/test5_10segs_weather_0_spawn_1/19-10-2018_12-47-37"


def ground_and_sky_depth(camera):
    """Ground 1.65 m below the camera, a wall at 40 m above the horizon on the left half, sky elsewhere."""
    rays = camera.pixel_rays(dtype=torch.float64)
    depth = torch.where(rays[..., 1] > 0, 1.65 / rays[..., 1], torch.full_like(rays[..., 1], math.inf))
    wall = (rays[..., 1] <= 0) & (rays[..., 0] < 0)
    depth[wall] = 40.0
    return depth.float()


def kitti_row(name, box, cols=15):
    loc, hwl, ry = ego_to_kitti_boxes(box)
    v = [0.1, 1, -1.2, 100, 150, 200, 260, *hwl[0].tolist(), *loc[0].tolist(), float(ry[0])]
    if cols == 16:
        v.append(0.9)
    return " ".join([name] + [str(x) for x in v[: cols - 1]])


def write_synthia(root, labels=None):
    folder = root / SEQ
    for sub in ("Depth", "labels_kitti", "RGB"):
        (folder / sub).mkdir(parents=True, exist_ok=True)
    depth = ground_and_sky_depth(SYNTHIA_CAMERA)
    for frame in ("000101", "000102", "000103"):
        Image.fromarray(encode_synthia_depth(depth)).save(folder / "Depth" / f"{frame}.png")
    rows = labels or [kitti_row("Car", CAR), kitti_row("DontCare", CAR, cols=16)]
    (folder / "labels_kitti/000101.txt").write_text("\n".join(rows) + "\n")
    (folder / "labels_kitti/000102.txt").write_text(kitti_row("Pedestrian", CAR) + "\n")  # no Car: not indexed
    (folder / "labels_kitti/000103.txt").write_text(kitti_row("Car", CAR) + "\n")
    return depth


def test_synthia_reads_rgba_depth_and_kitti_labels(tmp_path):
    expected = write_synthia(tmp_path)
    ds = SynthiaDataset(tmp_path, "train")
    assert len(ds) == 2 and len(SynthiaDataset(tmp_path, "train", only_with_car=False)) == 3
    s = ds[0]
    assert s.frame_id == f"{SEQ}/000101"
    assert (s.camera.width, s.camera.height, s.camera.fx, s.camera.cx, s.camera.cy) == (640, 480, 895.6921997070312, 320.0, 240.0)
    finite = torch.isfinite(expected)
    assert torch.isinf(s.depth[~finite]).all()
    step = 5000.0 / (2**24 - 1)  # 0.3 mm code step
    err = (s.depth[finite] - expected[finite]).abs()
    assert err.max() <= step * 0.5 + expected[finite].max() * 1e-7
    assert s.names == ["Car", "DontCare"]
    torch.testing.assert_close(s.boxes, torch.cat((CAR, CAR)).float(), atol=1e-5, rtol=0)
    torch.testing.assert_close(s.bbox2d[0], torch.tensor([100.0, 150, 200, 260]))
    assert s.occluded.tolist() == [1, 1] and s.truncated[0].item() == pytest.approx(0.1)


def test_synthia_depth_encoding_round_trip(tmp_path):
    d = torch.tensor([[0.0, 1.0, 80.0, 4999.0, math.inf]]).repeat(480, 128)
    p = tmp_path / "d.png"
    Image.fromarray(encode_synthia_depth(d)).save(p)
    back = read_synthia_depth(p)
    finite = torch.isfinite(d)
    assert torch.isinf(back[~finite]).all()
    assert (back[finite] - d[finite]).abs().max() < 5000.0 / (2**24 - 1)
    rgba = encode_synthia_depth(torch.tensor([[1.0]]))[0, 0].astype(np.int64)
    assert 5000 * (rgba[0] + 256 * rgba[1] + 65536 * rgba[2]) / (2**24 - 1) == pytest.approx(1.0, abs=2e-4)


def test_synthia_errors(tmp_path):
    with pytest.raises(FileNotFoundError, match="synthia-dataset.net"):
        SynthiaDataset(tmp_path, "train")
    write_synthia(tmp_path, labels=[kitti_row("Car", CAR, cols=14)])
    with pytest.raises(ValueError, match=r"000101.txt:1: KITTI label row has 14 columns"):
        SynthiaDataset(tmp_path, "train")[0]
    write_synthia(tmp_path, labels=[kitti_row("Car", CAR), kitti_row("Hovercraft", CAR)])
    with pytest.raises(ValueError, match=r"000101.txt:2: unknown class 'Hovercraft'"):
        SynthiaDataset(tmp_path, "train")[0]
    (tmp_path / SEQ / "Depth/000103.png").unlink()
    with pytest.raises(FileNotFoundError, match="000103.png"):
        SynthiaDataset(tmp_path, "train")[1]
    small = torch.ones(10, 10)
    Image.fromarray(encode_synthia_depth(small)).save(tmp_path / SEQ / "Depth/000103.png")
    with pytest.raises(ValueError, match="000103.png is 10x10"):
        SynthiaDataset(tmp_path, "train")[1]
