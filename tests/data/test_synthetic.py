"""Synthetic generator: analytic ray casting, label geometry, visibility fields, determinism, the on-disk round trip."""

import json
import math
from dataclasses import asdict

import numpy as np
import pytest
import torch

from lc_active.data.synthetic import (
    GeneratorConfig,
    Primitives,
    _layout,
    _poses,
    _primitives,
    _relief_and_rig,
    ensure_synthetic_dataset,
    generate_dataset,
    generate_frame,
    ground_depth,
    main,
    raycast,
)
from lc_active.data.vkitti import VKittiDataset, occlusion_level
from lc_active.errors import CorruptDataError
from lc_active.geometry.camera import PinholeCamera
from lc_active.geometry.frames import cam_to_ego

CFG = GeneratorConfig(scale=0.25)
CAM = CFG.camera()


def empty_prims():
    z = torch.zeros
    return dict(box_centre=z(0, 3), box_axes=z(0, 3, 3), box_half=z(0, 3), box_owner=z(0, dtype=torch.int64),
                cyl_centre=z(0, 3), cyl_axis=z(0, 3), cyl_radius=z(0), cyl_half=z(0), cyl_owner=z(0, dtype=torch.int64))  # fmt: skip


def test_raycast_analytic_wall_cylinder_and_ground():
    cam = PinholeCamera(64, 48, 40.0, 40.0, 32.0, 24.0)
    p = empty_prims()
    # a fronto-parallel box face at z = 10 covering x in [-2, 0], y in [-1, 1] (0.5 m deep)
    p.update(box_centre=torch.tensor([[-1.0, 0.0, 10.25]]), box_axes=torch.eye(3)[None], box_half=torch.tensor([[1.0, 1.0, 0.25]]),
             box_owner=torch.tensor([0]))  # fmt: skip
    # a vertical cylinder (axis along camera y) of radius 1 centred at x = 3, z = 8
    p.update(cyl_centre=torch.tensor([[3.0, 0.0, 8.0]]), cyl_axis=torch.tensor([[0.0, 1.0, 0.0]]),
             cyl_radius=torch.tensor([1.0]), cyl_half=torch.tensor([5.0]), cyl_owner=torch.tensor([1]))  # fmt: skip
    rays = cam.pixel_rays(dtype=torch.float64)
    rx, ry = rays[..., 0], rays[..., 1]
    t_ground = torch.where(ry > 0, 1.5 / ry, torch.full_like(ry, math.inf))  # the plane y = 1.5
    depth, owner, self_px, rect = raycast(cam, Primitives(**p), 2, t_ground.float(), tile=(8, 8))
    # expected: box face, cylinder (solve (t rx - 3)^2 + (t - 8)^2 = 1 for the near root), ground, sky
    in_face = (rx * 10 >= -2) & (rx * 10 <= 0) & (ry * 10).abs().le(1)
    a, b, c = rx**2 + 1, -2 * (3 * rx + 8), 9 + 64 - 1
    disc = b * b - 4 * a * c
    t_cyl = (-b - disc.clamp(min=0).sqrt()) / (2 * a)
    in_cyl = (disc >= 0) & ((t_cyl * ry).abs() <= 5)
    expected = torch.full_like(rx, math.inf)
    expected = torch.where(in_face, torch.full_like(rx, 10.0), expected)
    expected = torch.where(in_cyl & (t_cyl < expected), t_cyl, expected)
    expected = torch.minimum(expected, t_ground)
    finite = torch.isfinite(expected)
    assert torch.equal(torch.isfinite(depth), finite)
    torch.testing.assert_close(depth[finite].double(), expected[finite], atol=1e-4, rtol=1e-5)
    assert torch.equal(owner == 0, in_face & (10 < t_ground))
    assert self_px.tolist() == [int(in_face.sum()), int(in_cyl.sum())]
    vv, uu = torch.nonzero(in_face, as_tuple=True)
    assert rect[0].tolist() == [uu.min().item(), vv.min().item(), uu.max().item(), vv.max().item()]


def test_same_seed_same_output_other_seed_differs():
    a, b, c = generate_frame(CFG, 3, 1), generate_frame(CFG, 3, 1), generate_frame(CFG, 4, 1)
    assert torch.equal(a.depth, b.depth) and a.labels == b.labels and np.array_equal(a.rgb, b.rgb)
    assert not torch.equal(a.depth, c.depth)
    assert not torch.equal(a.depth, generate_frame(CFG, 3, 2).depth)


def test_ground_pixels_match_camera_height():
    f = generate_frame(CFG, 0, 0)
    v = torch.arange(CAM.height, dtype=torch.float64)[:, None].expand(CAM.height, CAM.width)
    expected = CFG.camera_height * CAM.fy / (v + 0.5 - CAM.cy)
    assert f.ground.sum() > 0.2 * f.ground.numel()
    torch.testing.assert_close(f.depth[f.ground].double(), expected[f.ground], rtol=1e-5, atol=1e-4)
    # the bottom-centre pixel sees the road right in front of the camera
    assert f.ground[-1, CAM.width // 2]


#: relief, crown and a pitching, rolling rig (tilts several times the presets' so that errors would show)
RELIEF = GeneratorConfig(scale=0.25, grade_std_pct=4.0, grade_correlation=0.5, cross_slope_pct=(2.0, 3.0),
                         pitch_std_deg=1.5, roll_std_deg=2.0)  # fmt: skip


@pytest.mark.parametrize("cfg", [CFG, RELIEF], ids=["flat", "relief"])
def test_round_trip_visible_pixels_inside_boxes_and_visibility_fields(tmp_path, cfg):
    frames = 3
    generate_dataset(tmp_path, frames, seed=7, cfg=cfg, world="w", progress=False)
    ds = VKittiDataset(tmp_path, worlds=["w"], variations=["clone"], scale=CFG.scale)
    assert len(ds) == frames
    n_checked = 0
    for i in range(frames):
        f = generate_frame(cfg, 7, i)
        s = ds[i]
        assert s.camera == CAM and len(s.names) == len(f.labels)
        # depth on disk = rendered depth within the 1 cm quantisation, sky = inf
        fin = torch.isfinite(f.depth)
        assert torch.equal(torch.isfinite(s.depth), fin)
        assert (s.depth[fin] - f.depth[fin]).abs().max() <= 0.0051
        pts = cam_to_ego(CAM.backproject(s.depth))  # (H, W, 3) ego frame
        ray_len = CAM.pixel_rays().norm(dim=-1)
        objects, street = _layout(np.random.default_rng([7, i]), cfg)
        surface, rig = _relief_and_rig(cfg, street, 7, i)
        labelled = [o for o in objects if o.name is not None]
        base, rot = _poses(labelled, surface)
        # true (tilted) box centres and axes in the ego frame, to tell each label's object and check its pixels
        centre_true = cam_to_ego(rig.to_camera(base + rot[:, :, 2] * torch.tensor([o.h / 2 for o in labelled], dtype=torch.float64)[:, None]))
        axes_true = cam_to_ego(rig.dir_to_camera(rot.transpose(1, 2)))  # (N, 3 axes, 3)
        for j, lab in enumerate(f.labels):
            mask = f.instance == j
            visible = int(mask.sum())
            assert visible > 0
            x, y, z, l, w, h, yaw = s.boxes[j].tolist()
            k = int((centre_true - torch.tensor([x, y, z], dtype=torch.float64)).norm(dim=-1).argmin())
            ob = labelled[k]
            assert (centre_true[k] - torch.tensor([x, y, z], dtype=torch.float64)).norm() < 1e-4  # the label keeps the centre
            # every visible pixel back-projects inside the object's own (tilted) box, within depth quantisation
            d = pts[mask].double() - centre_true[k]
            tol = 0.006 * ray_len[mask][:, None] + 1e-3
            assert ((d @ axes_true[k].T).abs() <= torch.tensor([l, w, h]) / 2 + tol).all(), (i, j, lab["label"])
            # ... and inside the upright label box, within what the dropped tilt moves a corner
            c, sn = math.cos(yaw), math.sin(yaw)
            local = torch.stack((c * d[:, 0] + sn * d[:, 1], -sn * d[:, 0] + c * d[:, 1], d[:, 2]), dim=-1)
            lean = math.sin(math.hypot(lab["rx"], lab["rz"])) * max(l, w, h)
            assert (local.abs() <= torch.tensor([l, w, h]) / 2 + tol + lean).all(), (i, j, lab["label"])
            # occupancy = visible / pixels when drawn alone (rendered independently here)
            alone = _primitives([ob], surface, rig)
            _, own, self_px, rect = raycast(CAM, alone, 1, ground_depth(CAM, surface, rig))
            assert int(self_px[0]) == int(f.self_pixels[j]) == int((own == 0).sum())
            assert lab["occupr"] == pytest.approx(visible / int(self_px[0]), abs=1e-6)
            assert float(s.occluded[j]) == float(occlusion_level(torch.tensor([lab["occupr"]]), cfg.occlusion_thresholds)[0])
            # the 2D box is the object's pixel extent when drawn alone, and holds every visible pixel
            vv, uu = torch.nonzero(mask, as_tuple=True)
            assert s.bbox2d[j].tolist() == [float(v) for v in rect[0].tolist()]
            assert uu.min() >= s.bbox2d[j, 0] and uu.max() <= s.bbox2d[j, 2] and vv.min() >= s.bbox2d[j, 1] and vv.max() <= s.bbox2d[j, 3]
            # truncation: the label box drawn alone on a 3x canvas, its pixel rectangle's share outside the image
            if lab["truncr"] < 1.0:
                big = PinholeCamera(3 * CAM.width, 3 * CAM.height, CAM.fx, CAM.fy, CAM.cx + CAM.width, CAM.cy + CAM.height)
                # the upright label box as one primitive in the camera frame (x right, y down, z forward)
                cam_axes = torch.tensor([[-sn, 0.0, c], [-c, 0.0, -sn], [0.0, -1.0, 0.0]])
                p = empty_prims()
                p.update(box_centre=torch.tensor([[-y, -z, x]]), box_axes=cam_axes[None], box_half=torch.tensor([[l, w, h]]) / 2,
                         box_owner=torch.tensor([0]))  # fmt: skip
                no_ground = torch.full((big.height, big.width), math.inf)
                _, _, _, r = raycast(big, Primitives(**p), 1, no_ground)
                u0, v0, u1, v1 = (r[0] - torch.tensor([CAM.width, CAM.height] * 2)).tolist()
                area = (u1 - u0 + 1) * (v1 - v0 + 1)
                inside = max(0, min(u1, CAM.width - 1) - max(u0, 0) + 1) * max(0, min(v1, CAM.height - 1) - max(v0, 0) + 1)
                assert lab["truncr"] == pytest.approx(1 - inside / area, abs=0.05), (i, j)
            expected_name = "DontCare" if visible < cfg.dontcare_min_pixels or lab["truncr"] > cfg.dontcare_max_truncation else ob.name
            assert s.names[j] == expected_name
            n_checked += 1
    assert n_checked >= 10


def test_statistics_cli_and_manifest(tmp_path, capsys):
    main(["--out", str(tmp_path), "--frames", "4", "--seed", "5", "--scale", "0.25", "--world", "train"])
    out = capsys.readouterr().out
    assert "cars per frame" in out and "distance histogram" in out and "occluded" in out
    m = json.loads((tmp_path / "manifest_train.json").read_text())
    assert m["seed"] == 5 and m["frames"] == 4 and m["generator"]["scale"] == 0.25 and m["camera"]["width"] == CAM.width
    assert sum(m["statistics"]["distance_histogram"].values()) == m["statistics"]["label_counts"].get("Car", 0)


def test_ensure_generates_once_and_refuses_other_parameters(tmp_path, capsys):
    splits = {"train": {"frames": 2, "seed": 0}, "test": {"frames": 1, "seed": 1}}
    ensure_synthetic_dataset(tmp_path, splits, {"scale": 0.25})
    assert "Generating the synthetic 'train' split" in capsys.readouterr().out
    ensure_synthetic_dataset(tmp_path, splits, {"scale": 0.25})
    assert "Generating" not in capsys.readouterr().out
    assert len(VKittiDataset(tmp_path, ["test"], ["clone"], scale=0.25)) == 1
    with pytest.raises(ValueError, match="other parameters"):
        ensure_synthetic_dataset(tmp_path, splits, {"scale": 0.25, "max_forward": 30.0})
    with pytest.raises(ValueError, match="distinct seeds"):
        ensure_synthetic_dataset(tmp_path, {"a": {"frames": 1, "seed": 0}, "b": {"frames": 1, "seed": 0}})
    # only the worlds read are generated (and their seeds alone must differ); a world read without a split is named
    ensure_synthetic_dataset(tmp_path / "r", {"a": {"frames": 1, "seed": 0}, "b": {"frames": 1, "seed": 0}}, {"scale": 0.25}, read=[["a"]])
    assert [p.name for p in (tmp_path / "r").glob("manifest_*.json")] == ["manifest_a.json"]
    with pytest.raises(ValueError, match=r"read worlds \['c'\] that data.prepare.splits does not define"):
        ensure_synthetic_dataset(tmp_path / "r", {"a": {"frames": 1, "seed": 0}}, {"scale": 0.25}, read=[["a"], ["c"]])


def test_a_manifest_written_before_a_field_was_added_matches_at_the_fields_default(tmp_path, capsys):
    splits = {"a": {"frames": 1, "seed": 0}}
    ensure_synthetic_dataset(tmp_path, splits, {"scale": 0.25})
    manifest = tmp_path / "manifest_a.json"
    old = json.loads(manifest.read_text())
    del old["generator"]["pedestrian_prob"]  # as every split made before the knob existed
    manifest.write_text(json.dumps(old))
    capsys.readouterr()
    ensure_synthetic_dataset(tmp_path, splits, {"scale": 0.25})
    assert "Generating" not in capsys.readouterr().out
    with pytest.raises(ValueError, match="other parameters"):
        ensure_synthetic_dataset(tmp_path, splits, {"scale": 0.25, "pedestrian_prob": 0.3})


def test_the_share_of_streets_with_pedestrians_is_pedestrian_prob():
    def with_pedestrians(cfg, n=400):
        return np.array([any(o.name == "Pedestrian" for o in _layout(np.random.default_rng([7, i]), cfg)[0]) for i in range(n)])

    always = with_pedestrians(GeneratorConfig(pedestrians=(1, 11), pedestrian_prob=1.0)).mean()
    assert always > 0.9  # a street that draws pedestrians can still find no free spot for them, rarely
    assert not with_pedestrians(GeneratorConfig(pedestrians=(1, 11), pedestrian_prob=0.0), 100).any()
    share = with_pedestrians(GeneratorConfig(pedestrians=(1, 11), pedestrian_prob=0.3)).mean()
    assert abs(share - 0.3 * always) < 4 * 0.023  # binomial sd of 400 streets at 0.3: 2.3 points


def test_a_single_beam_at_lidar_height_sees_only_the_cabin_of_a_car():
    """Cars are body + cabin + wheels: at 1.35 m above the ground (0.3 m below the camera) only the cabin,
    at most 60% of the car's length and away from its ends, is there, while the body reaches the ends."""
    cfg = GeneratorConfig(scale=0.5)
    cam = cfg.camera()
    n_cars = 0
    for i in range(8):
        f = generate_frame(cfg, 11, i)
        pts = cam_to_ego(cam.backproject(torch.where(torch.isfinite(f.depth), f.depth, torch.zeros_like(f.depth))))
        for j, lab in enumerate(f.labels):
            if lab["orig_label"] != "Car" or lab["occluded"] != 0 or lab["truncr"] > 0:
                continue
            p = pts[f.instance == j]
            yaw = -lab["ry"] - math.pi / 2
            along = (p[:, 0] - lab["z3d"]) * math.cos(yaw) + (p[:, 1] + lab["x3d"]) * math.sin(yaw)
            beam = (p[:, 2] + 0.3).abs() < 0.03
            body = (p[:, 2] + 1.65 - 0.5).abs() < 0.1  # 0.4-0.6 m above the ground
            if beam.sum() < 5 or body.sum() < 5:
                continue
            n_cars += 1
            # cabin: length <= 0.6 l, centre shifted back by <= 0.1 l -> |along| <= 0.4 l; the body reaches the ends
            assert along[beam].abs().max() <= 0.4 * lab["l3d"] + 0.05
            assert (along[beam].max() - along[beam].min()) <= 0.6 * lab["l3d"] + 0.05
            assert along[body].abs().max() >= lab["l3d"] / 2 - 0.15  # a pixel at 25 m spans 7 cm
    assert n_cars >= 3


def test_extrinsics_give_the_ground_plane_under_the_tilted_rig(tmp_path):
    """The reader's ground plane (from the written world->camera matrices) against the rendered road: every
    ground pixel, back-projected from its depth, lies on it (flat ground, a pitching and rolling body); and a
    split made before the poses were written gets the same file back, without re-rendering."""
    cfg = GeneratorConfig(scale=0.25, pitch_offset_deg=0.5, pitch_std_deg=1.5, roll_std_deg=2.0)
    frames = 3
    ensure_synthetic_dataset(tmp_path, {"w": {"frames": frames, "seed": 7}}, asdict(cfg))
    ds = VKittiDataset(tmp_path, worlds=["w"], variations=["clone"], scale=cfg.scale, ground_up_axis="z")
    cam = cfg.camera()
    heights = []
    for i in range(frames):
        scene, f = ds[i], generate_frame(cfg, 7, i)
        n, d = scene.ground[:3].double(), float(scene.ground[3])
        assert float(n.norm()) == pytest.approx(1.0, abs=1e-6)
        v, u = torch.nonzero(f.ground, as_tuple=True)
        z = f.depth[v, u].double()
        pts = torch.stack(((u + 0.5 - cam.cx) / cam.fx * z, (v + 0.5 - cam.cy) / cam.fy * z, z), dim=1)
        heights.append((pts @ n + d).abs().max())
        assert float(heights[-1]) < 1e-3 * float(z.max())  # float32 depth
        assert d == pytest.approx(cfg.camera_height, abs=0.01)  # the camera above the level ground, tilted body
    assert VKittiDataset(tmp_path, worlds=["w"], variations=["clone"], scale=cfg.scale)[0].ground is None
    extrinsics = tmp_path / "vkitti_1.3.1_extrinsicsgt" / "w_clone.txt"
    written = extrinsics.read_text()
    extrinsics.unlink()
    ensure_synthetic_dataset(tmp_path, {"w": {"frames": frames, "seed": 7}}, asdict(cfg))
    assert extrinsics.read_text() == written
    extrinsics.write_text(written.replace(" 0 0 0 1\n", " 0 0 1\n", 1))
    with pytest.raises(CorruptDataError, match="columns"):
        VKittiDataset(tmp_path, worlds=["w"], variations=["clone"], scale=cfg.scale, ground_up_axis="z")
