"""The whole SECOND model: shapes, presets, bad input, and overfitting synthetic scenes on CPU."""

import math
from pathlib import Path

import pytest
import torch

from lc_active.models.second import SECOND
from lc_active.uncertainty import uncertainty_map

CONF = Path(__file__).resolve().parents[2] / "conf"


@pytest.fixture(autouse=True)
def one_thread():
    """On this shared 2-core machine two OpenMP threads contending with other processes made a step 15x slower
    (2.5 s vs 0.17 s); one thread is predictable."""
    n = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(n)


def tiny(**kw):
    """A 20 x 20 m model (BEV 50 x 50 cells of 0.4 m) small enough for unit tests."""
    args = dict(point_cloud_range=[0, -10, -3, 20, 10, 1], middle_channels=[8, 16, 16, 16], rpn_filters=32, rpn_layers=1,
                rpn_upsample_filters=32, post_center_range=[0, -10, -2.2, 20, 10, 0.8])
    args.update(kw)
    return SECOND(**args)


# ---------------------------------------------------------------- synthetic scenes: car surfaces + ground
def box_surface_points(box, n, g):
    """n points uniformly on the 4 vertical faces of an ego box (feature 1.0): (n, 4) ``(x, y, z, f)``."""
    x, y, z, l, w, h, yaw = box.tolist()
    per = torch.rand(n, generator=g) * 2 * (l + w)  # arc length along the perimeter
    u, v = torch.empty(n), torch.empty(n)
    s1, s2, s3 = per < l, (per >= l) & (per < l + w), (per >= l + w) & (per < 2 * l + w)
    s4 = per >= 2 * l + w
    u[s1], v[s1] = per[s1] - l / 2, -w / 2
    u[s2], v[s2] = l / 2, per[s2] - l - w / 2
    u[s3], v[s3] = 1.5 * l + w - per[s3], w / 2
    u[s4], v[s4] = -l / 2, 2 * l + 1.5 * w - per[s4]
    c, s = math.cos(yaw), math.sin(yaw)
    zz = z - h / 2 + torch.rand(n, generator=g) * h
    return torch.stack([x + c * u - s * v, y + s * u + c * v, zz, torch.ones(n)], 1)


def make_scene(seed, n_cars=2, n_per_car=300, n_ground=400, x_max=20.0, y_half=8.0):
    g = torch.Generator().manual_seed(seed)
    r = lambda: torch.rand(1, generator=g).item()  # noqa: E731
    boxes = []
    while len(boxes) < n_cars:
        b = torch.tensor([4 + r() * (x_max - 8), (2 * r() - 1) * (y_half - 3), -1.0 + 0.1 * (r() - 0.5),
                          3.9 + 0.3 * (r() - 0.5), 1.6 + 0.1 * (r() - 0.5), 1.56, (2 * r() - 1) * math.pi])
        if all(torch.dist(b[:2], o[:2]) > 6 for o in boxes):
            boxes.append(b)
    boxes = torch.stack(boxes)
    pts = [box_surface_points(b, n_per_car, g) for b in boxes]
    pts.append(torch.stack([torch.rand(n_ground, generator=g) * x_max, (2 * torch.rand(n_ground, generator=g) - 1) * y_half,
                            torch.full((n_ground,), -1.78), torch.ones(n_ground)], 1))  # flat ground 1.78 m below
    return torch.cat(pts), boxes


def batch_points(clouds):
    return torch.cat([torch.cat([torch.full((p.shape[0], 1), float(i)), p], 1) for i, p in enumerate(clouds)])


# ---------------------------------------------------------------- shapes and presets
def test_forward_shapes_and_anchor_grid():
    m = tiny()
    pts, gt = make_scene(0)
    out = m(batch_points([pts, pts[:100]]), 2)
    assert m.anchors.shape == (2, 50, 50, 7) and m.anchor_grid_shape == (2, 50, 50)
    assert out["cls_logits"].shape == (2, 2, 50, 50)
    assert out["box_preds"].shape == (2, 2, 50, 50, 7)
    assert out["dir_logits"].shape == (2, 2, 50, 50, 2)
    assert out["num_voxels"].shape == (2,) and out["num_voxels"][0] > out["num_voxels"][1] > 0
    losses = m.loss(out, [gt, gt[:1]])
    assert set(losses) >= {"loss", "cls", "loc", "dir"} and torch.isfinite(losses["loss"])


def _compose(name):
    from hydra import compose, initialize_config_dir

    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        return compose(overrides=[f"+model={name}"]).model


def test_presets_compose_and_instantiate():
    from hydra.utils import instantiate
    from omegaconf import OmegaConf

    paper, cpu = _compose("second"), _compose("second_cpu")
    p, c = OmegaConf.to_container(paper), OmegaConf.to_container(cpu)
    changed = {k for k in p if p[k] != c[k]}
    assert changed == {"voxel_size", "middle_channels", "rpn_filters", "rpn_layers", "rpn_upsample_filters"}  # same range
    assert p["point_cloud_range"] == [0.0, -40.0, -3.0, 70.4, 40.0, 1.0] and p["voxel_size"] == [0.05, 0.05, 0.1]
    assert p["max_voxels_train"] == 17000 and p["max_voxels_eval"] == 40000 and "batch_size" not in p["optim"]  # data.batch_size
    mp, mc = instantiate(paper), instantiate(cpu)
    assert isinstance(mp, SECOND) and isinstance(mc, SECOND)
    assert mp.middle.sparse_shape == [41, 1600, 1408] and mp.middle.out_channels == 128 and mp.anchor_grid_shape == (2, 200, 176)
    # 0.08 m voxels: grid (880, 1000, 40), BEV 8x coarser = (125, 110) cells of 0.64 m
    assert mc.middle.sparse_shape == [41, 1000, 880] and mc.anchor_grid_shape == (2, 125, 110)
    assert abs(float(mc.anchors[0, 0, 1, 0] - mc.anchors[0, 0, 0, 0]) - 0.64) < 1e-5
    assert mp.optim_hparams["lr_max"] == 2.25e-3 and mp.optim_hparams["weight_decay"] == 0.01
    # the four-heading variant changes the anchors' headings and their matching rule, nothing else
    headings = OmegaConf.to_container(_compose("second_cpu_headings"))
    assert {k for k in c if c[k] != headings[k]} == {"anchor_rotations", "matching"}
    mh = instantiate(_compose("second_cpu_headings"))
    assert mh.anchor_grid_shape == (4, 125, 110) and mh.assign_cfg["matching"] == "rotated"
    assert torch.allclose(mh.anchors[:, 0, 0, 6], torch.tensor([0.0, math.pi / 4, math.pi / 2, 3 * math.pi / 4]))


def test_paper_preset_forward_on_a_single_beam_cloud():
    m = SECOND()  # defaults are the paper's values
    m.eval()
    ang = torch.linspace(-0.7, 0.7, 200)
    pts = torch.stack([torch.zeros(200), 20 * torch.cos(ang), 20 * torch.sin(ang), torch.full((200,), -0.3), torch.ones(200)], 1)
    with torch.no_grad():
        out = m(pts, 1)
    assert out["cls_logits"].shape == (1, 2, 200, 176)
    dets = m.predict(out)
    assert len(dets) == 1 and dets[0]["boxes"].shape[1] == 7


# ---------------------------------------------------------------- bad input
@pytest.mark.parametrize("case", ["empty", "all_nan", "all_outside", "bad_batch_index"])
def test_clouds_without_valid_points(case):
    m = tiny()
    pts = {
        "empty": torch.zeros(0, 5),
        "all_nan": torch.full((10, 5), float("nan")),
        "all_outside": torch.tensor([[0.0, -5.0, 0, 0, 1], [1.0, 30.0, 0, 0, 1], [0.0, 5.0, 50.0, 0, 1], [1.0, 5.0, 0.0, 9.0, 1]]),
        "bad_batch_index": torch.tensor([[2.0, 5.0, 0, -1, 1], [-1.0, 5.0, 0, -1, 1]]),
    }[case]
    for train in (True, False):
        m.train(train)
        out = m(pts, 2)
        assert out["num_voxels"].tolist() == [0, 0]
        assert all(torch.isfinite(v).all() for v in out.values())
        loss = m.loss(out, [torch.tensor([[8.0, 0.0, -1.0, 3.9, 1.6, 1.56, 0.0]]), torch.zeros(0, 7)])
        assert torch.isfinite(loss["loss"])
        if train:
            loss["loss"].backward()
        dets = m.predict(out)
        assert [d["boxes"].shape for d in dets] == [(0, 7), (0, 7)] and [d["scores"].shape for d in dets] == [(0,), (0,)]
        ent, grid = uncertainty_map(out["cls_logits"], m.anchors)
        assert ent.shape == (2, 50, 50) and torch.isfinite(ent).all() and ((ent >= 0) & (ent <= 1)).all()
        assert (grid.nx, grid.nz) == (50, 50)


def test_empty_cloud_gives_no_detections_even_with_a_confident_head():
    m = tiny()
    m.eval()
    with torch.no_grad():
        m.head.conv_cls.bias.fill_(5.0)  # every anchor would score 0.99 on an empty map
        pts, _ = make_scene(3)
        out = m(batch_points([pts]), 2)  # sample 1 is empty
    assert out["num_voxels"][1] == 0 and torch.sigmoid(out["cls_logits"][1]).min() > 0.9
    dets = m.predict(out)
    assert dets[0]["boxes"].shape[0] > 0 and dets[1]["boxes"].shape == (0, 7)


def test_empty_batch_keeps_all_parameters_in_the_graph():
    m = tiny()
    m.train()
    m.loss(m(torch.zeros(0, 5), 2), [torch.zeros(0, 7)] * 2)["loss"].backward()
    assert all(p.grad is not None for p in m.parameters())


def test_one_empty_sample_in_a_batch_and_mixed_bad_rows():
    m = tiny()
    m.eval()
    pts, _ = make_scene(1)
    bad = torch.tensor([[0.0, float("nan"), 0, 0, 1], [0.0, 1e6, 0, 0, 1], [0.0, 5, 5, 5, float("inf")]])
    clean = batch_points([pts])
    with torch.no_grad():
        a = m(torch.cat([clean, bad]), 2)
        b = m(clean, 2)
    assert a["num_voxels"].tolist() == b["num_voxels"].tolist() and a["num_voxels"][1] == 0
    assert torch.equal(a["cls_logits"], b["cls_logits"])


def test_more_voxels_than_max():
    m = tiny(max_voxels_train=500, max_voxels_eval=700)
    pts, _ = make_scene(2, n_per_car=2000, n_ground=3000)
    bp = batch_points([pts])
    m.train()
    assert m(bp, 1)["num_voxels"].tolist() == [500]
    m.eval()
    with torch.no_grad():
        assert m(bp, 1)["num_voxels"].tolist() == [700]


def test_wrong_shapes_raise():
    m = tiny()
    with pytest.raises(ValueError):
        m(torch.zeros(5, 4), 1)
    with pytest.raises(ValueError):
        m(torch.zeros(0, 5), 0)
    out = m(torch.zeros(0, 5), 2)
    with pytest.raises(ValueError):
        m.loss(out, [torch.zeros(0, 7)])


@pytest.mark.skipif(not torch.cuda.is_available(), reason="needs CUDA")
def test_runs_on_cuda():
    m = tiny().cuda()
    pts, gt = make_scene(0)
    out = m(batch_points([pts]).cuda(), 1)
    assert out["cls_logits"].is_cuda
    m.loss(out, [gt.cuda()])["loss"].backward()


# ---------------------------------------------------------------- overfitting
def _recalibrate_batchnorm(model, points, batch_size):
    """BN momentum is 0.01 (SECOND), so after ~100 steps the running stats are not converged; estimate them
    exactly from the training batch (cumulative average over one pass) before evaluating."""
    for mod in model.modules():
        if isinstance(mod, torch.nn.modules.batchnorm._BatchNorm):
            mod.reset_running_stats()
            mod.momentum = None
    model.train()
    with torch.no_grad():
        model(points, batch_size)
    model.eval()


@pytest.mark.parametrize("class_head", ["anchors", "heading"])
def test_overfits_synthetic_scenes_and_detects_the_cars(class_head):
    """Cars at any heading: with ``class_head="heading"`` the heading softmax must pick each car's anchor heading."""
    from lc_active.geometry.iou import bev_iou

    torch.manual_seed(0)
    scenes = [make_scene(i) for i in range(4)]
    pts = batch_points([p for p, _ in scenes])
    gts = [b for _, b in scenes]
    m = tiny(class_head=class_head)
    m.train()
    opt = torch.optim.Adam(m.parameters(), lr=3e-3)
    losses = []
    for _ in range(150):
        out = m(pts, 4)
        loss = m.loss(out, gts)["loss"]
        opt.zero_grad()
        loss.backward()
        opt.step()
        losses.append(float(loss.detach()))
    first, last = losses[0], sum(losses[-5:]) / 5
    assert last < first / 10, (first, last)

    _recalibrate_batchnorm(m, pts, 4)
    with torch.no_grad():
        dets = m.predict(m(pts, 4))
    for det, gt in zip(dets, gts):
        assert det["boxes"].shape[0] >= 1
        iou = bev_iou(gt, det["boxes"])  # (M, D)
        assert (iou.max(dim=1).values > 0.5).all(), (gt, det)
        # the box axis is right (within 0.3 rad modulo pi). The heading sign (direction classifier, loss weight
        # 0.2) is not always learnt in 150 steps; its decoding is tested exactly in test_second_units.py.
        best = det["boxes"][iou.argmax(dim=1)]
        dyaw = torch.remainder(best[:, 6] - gt[:, 6] + math.pi / 2, math.pi) - math.pi / 2
        assert (dyaw.abs() < 0.3).all(), dyaw


def test_paper_optimiser_schedule():
    from lc_active.models.second import build_optimizer

    p = torch.nn.Parameter(torch.ones(3))
    opt, sched = build_optimizer([p], **{**_compose_optim(), "total_steps": 100})
    lrs, betas = [], []
    for _ in range(100):
        lrs.append(opt.param_groups[0]["lr"])
        betas.append(opt.param_groups[0]["betas"][0])
        opt.step()
        sched.step()
    assert isinstance(opt, torch.optim.AdamW) and opt.param_groups[0]["weight_decay"] == 0.01
    assert abs(lrs[0] - 2.25e-4) < 1e-9 and abs(max(lrs) - 2.25e-3) < 1e-9 and 35 <= lrs.index(max(lrs)) <= 41
    assert abs(lrs[-1] - 2.25e-8) < 1e-9
    assert abs(betas[0] - 0.95) < 1e-9 and abs(min(betas) - 0.85) < 1e-9


def _compose_optim():
    from omegaconf import OmegaConf

    return OmegaConf.to_container(_compose("second").optim)


def test_forward_is_bit_identical_at_two_threads_and_matches_one_thread():
    """Issue: spconv's CPU convolutions at 2 threads gave different logits for the same cloud.
    Non-trivial BatchNorm statistics amplify any rounding difference (that is how the bug showed up)."""
    torch.manual_seed(0)
    model = tiny().eval()
    for m in model.modules():
        if isinstance(m, (torch.nn.BatchNorm1d, torch.nn.BatchNorm2d)):
            m.running_var.uniform_(0.3, 2.0)
            m.running_mean.uniform_(-0.2, 0.2)
    g = torch.Generator().manual_seed(1)
    n = 6000
    pts = torch.stack([torch.randint(0, 2, (n,), generator=g).float(), torch.rand(n, generator=g) * 20,
                       torch.rand(n, generator=g) * 20 - 10, torch.rand(n, generator=g) * 3 - 2.5, torch.rand(n, generator=g)], 1)
    torch.set_num_threads(2)
    with torch.no_grad():
        runs = [model(pts, 2) for _ in range(4)]
    assert torch.get_num_threads() == 2  # the caller's setting is restored
    torch.set_num_threads(1)
    with torch.no_grad():
        one = model(pts, 2)
    for out in runs:
        for key in ("cls_logits", "box_preds", "dir_logits"):
            assert torch.equal(out[key], one[key]), key
    dets = [model.predict(o) for o in runs]
    for d in dets[1:]:
        for a, b in zip(d, dets[0]):
            assert torch.equal(a["boxes"], b["boxes"]) and torch.equal(a["scores"], b["scores"])


# ---------------------------------------------------------------- box targets only where the car has points
def test_regressed_positives_by_hand():
    from lc_active.models.second.targets import regressed_positives

    gt = [torch.tensor([[10.0, 0.0, -1.0, 4.0, 2.0, 1.5, 0.0], [10.0, 5.0, -1.0, 4.0, 2.0, 1.5, math.pi / 2]]),
          torch.zeros(0, 7)]
    # sample 0: two points in car 0 (one 5 cm outside its side: within the 0.1 m margin), one in car 1's rotated
    # footprint (1.9 m along its heading, ego y), one in nobody's; sample 1's point lies in car 0 of sample 0
    points = torch.tensor([[0, 11.0, 0.5, -1.0, 1.0], [0, 10.0, 1.05, -1.0, 1.0], [0, 10.0, 6.9, -1.0, 1.0],
                           [0, 30.0, 0.0, -1.0, 1.0], [1, 10.0, 0.0, -1.0, 1.0]])
    matched = torch.tensor([[0, 1, -1, 0, 1], [-1, -1, -1, -1, -1]])
    assert regressed_positives(matched, gt, points, 1).tolist() == [[True, True, False, True, True], [False] * 5]
    assert regressed_positives(matched, gt, points, 2).tolist() == [[True, False, False, True, False], [False] * 5]
    assert regressed_positives(matched, gt, points, 3).tolist() == [[False] * 5, [False] * 5]


def test_without_points_on_a_car_only_its_class_is_trained():
    torch.manual_seed(0)
    pts, gt = make_scene(0)  # two cars with points
    hidden = torch.tensor([[15.0, -9.0, -1.0, 3.9, 1.6, 1.56, 0.0]])  # a third labelled car, beyond the ground: no point
    gts = [torch.cat((gt, hidden))]
    m = tiny(regress_min_points=1)
    out = m(batch_points([pts]), 1)
    with pytest.raises(ValueError, match="input cloud"):
        m.loss(out, gts)
    out["box_preds"].retain_grad()
    out["cls_logits"].retain_grad()
    losses = m.loss(out, gts, batch_points([pts]))
    losses["loss"].backward()
    from lc_active.models.second.targets import assign_targets

    t = assign_targets(m.anchors.reshape(-1, 7), gts, **m.assign_cfg)
    on_hidden = (t["matched_gt"][0] == 2).view(m.anchor_grid_shape)
    on_seen = ((t["matched_gt"][0] == 0) | (t["matched_gt"][0] == 1)).view(m.anchor_grid_shape)
    assert on_hidden.any() and on_seen.any()
    box_grad = out["box_preds"].grad[0].abs().sum(-1)
    assert (box_grad[on_hidden] == 0).all() and (box_grad[on_seen] > 0).all()
    assert (out["cls_logits"].grad[0][on_hidden] != 0).all()  # still a positive for the classifier
    assert losses["num_regressed"] == int(on_seen.sum()) and losses["num_pos"] == int((on_seen | on_hidden).sum())
    # with points on every car the loss is SECOND's
    second = tiny()
    second.load_state_dict(m.state_dict())
    out2 = second(batch_points([pts]), 1)
    torch.testing.assert_close(m.loss(out2, [gt], batch_points([pts]))["loss"], second.loss(out2, [gt])["loss"])
    with pytest.raises(ValueError, match="regress_min_points"):
        tiny(regress_min_points=-1)
