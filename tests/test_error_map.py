"""The error head and its map (lc_active.error_map): targets against hand-worked geometry and the oracle's rule, the
head's isolation from the detector, and its map in the loop."""

import math

import pytest
import torch

from lc_active.error_map import FOOTPRINT_MARGIN_M, error_boxes, error_loss, error_probability_map, error_target_map
from lc_active.models.second import SECOND
from lc_active.models.second.anchors import make_anchors


def grid_anchors(x_max=20.0, y_half=10.0, cells=(50, 50)):
    """(2, NY, NX, 7) anchors of a 20 x 20 m grid of 0.4 m cells (centres at 0.2, 0.6, ... m)."""
    return make_anchors([0.0, -y_half, -3.0, x_max, y_half, 1.0], cells, (3.9, 1.6, 1.56), -1.0, (0.0, math.pi / 2))


def box(x, y, yaw=0.0, l=3.9, w=1.6, z=-1.0, h=1.5):
    return torch.tensor([x, y, z, l, w, h, yaw], dtype=torch.float64)


def test_target_map_marks_exactly_the_cells_whose_centres_lie_in_the_grown_footprint():
    """An axis-aligned 3.9 x 1.6 m car at (10, 0) and the same car turned by 90 degrees at (5, 5): a cell is marked
    iff its centre is within half the size plus the margin of the centre along the car's own axes, worked by hand
    on the cell centres; any height (the box's z plays no part)."""
    anchors = grid_anchors()
    xs, ys = anchors[0, 0, :, 0].double(), anchors[0, :, 0, 1].double()
    target = error_target_map([torch.stack((box(10.0, 0.0, z=-1.0), box(5.0, 5.0, math.pi / 2, z=7.0)))], anchors)[0]
    m = FOOTPRINT_MARGIN_M
    dx, dy = (xs[None, :] - 10.0).abs(), (ys[:, None] - 0.0).abs()
    first = (dx <= 3.9 / 2 + m) & (dy <= 1.6 / 2 + m)
    dx2, dy2 = (xs[None, :] - 5.0).abs(), (ys[:, None] - 5.0).abs()
    second = (dx2 <= 1.6 / 2 + m) & (dy2 <= 3.9 / 2 + m)  # turned: its length lies along ego y
    assert torch.equal(target.bool(), first | second)
    # x centres 0.2 + 0.4 i, y centres -9.8 + 0.4 j. First: x in [7.73, 12.27] holds 7.8 .. 12.2 (12), y in
    # [-1.12, 1.12] holds -1.0 .. 1.0 (6). Second: x in [3.88, 6.12] holds 4.2 .. 5.8 (5), y in [2.73, 7.27] 3.0 .. 7.0 (11)
    assert int(first.sum()) == 12 * 6 and int(second.sum()) == 5 * 11


def test_target_map_is_empty_without_errors_and_keeps_the_batch():
    anchors = grid_anchors()
    target = error_target_map([torch.zeros(0, 7), box(10.0, 0.0)[None]], anchors)
    assert target.shape == (2, 50, 50) and float(target[0].sum()) == 0.0 and float(target[1].sum()) > 0


def test_error_boxes_follow_the_oracles_rule():
    """GT cars: one matched by a detection (the same box), one missed (its only detection lies 1.5 m along its
    length: 3D IoU 2.4 / 5.4 = 0.44 <= 0.7), one whose detection scores under the threshold (missed). Detections: the off one matches nothing (a false positive), one on a van is neutral
    (neither), one far from everything is a false positive."""
    gts = torch.stack((box(10, 0), box(20, 5), box(30, -5)))
    van = box(15, -8, l=5.0, w=2.0)[None]
    dets = torch.stack((box(10, 0), box(21.5, 5), box(30, -5), box(15, -8, l=5.0, w=2.0), box(40, 8)))
    scores = torch.tensor([0.9, 0.8, 0.2, 0.7, 0.6])
    out = error_boxes([{"boxes": dets, "scores": scores}], [gts], [van], score_threshold=0.3, match_iou=0.7)[0]
    expected = torch.stack((box(20, 5), box(30, -5), box(21.5, 5), box(40, 8)))  # missed cars first, then FPs
    torch.testing.assert_close(out, expected)
    with pytest.raises(ValueError, match="detection sets"):
        error_boxes([], [gts])


def test_error_loss_is_the_mean_binary_cross_entropy():
    logits = torch.tensor([[[0.0, 2.0], [-1.0, 3.0]]])
    target = torch.tensor([[[1.0, 0.0], [0.0, 1.0]]])
    p = torch.sigmoid(logits)
    by_hand = -(target * p.log() + (1 - target) * (1 - p).log()).mean()
    torch.testing.assert_close(error_loss(logits, target), by_hand)
    with pytest.raises(ValueError, match="differ"):
        error_loss(logits, target[..., :1])


def tiny(**kw):
    args = dict(point_cloud_range=[0, -10, -3, 20, 10, 1], middle_channels=[8, 16, 16, 16], rpn_filters=32, rpn_layers=1,
                rpn_upsample_filters=32, post_center_range=[0, -10, -2.2, 20, 10, 0.8])
    return SECOND(**args, **kw)


def cloud(seed=0, n=3000):
    g = torch.Generator().manual_seed(seed)
    pts = torch.rand(n, 4, generator=g) * torch.tensor([20.0, 20.0, 3.0, 1.0]) + torch.tensor([0.0, -10.0, -2.5, 0.0])
    return torch.cat((torch.zeros(n, 1), pts), 1)


def test_the_error_head_leaves_the_detector_as_without_it():
    """Same seed with and without the head: the same detector weights, the same outputs, the same next random draw
    (its weights come from a forked generator); the head's loss sends no gradient into the detector (detached)."""
    torch.manual_seed(3)
    plain = tiny()
    after_plain = torch.rand(3)
    torch.manual_seed(3)
    with_head = tiny(error_head=True)
    assert torch.equal(torch.rand(3), after_plain)
    head_keys = {k for k in with_head.state_dict() if k.startswith("error_head.")}
    assert head_keys and set(with_head.state_dict()) - head_keys == set(plain.state_dict())
    for k, v in plain.state_dict().items():
        assert torch.equal(v, with_head.state_dict()[k]), k
    plain.eval(), with_head.eval()
    a, b = plain(cloud(), 1), with_head(cloud(), 1)
    assert b["error_logits"].shape == a["cls_logits"].shape[:1] + a["cls_logits"].shape[2:]
    for k in ("cls_logits", "box_preds", "dir_logits"):
        assert torch.equal(a[k], b[k]), k
    with_head.train()
    logits = with_head(cloud(1), 1)["error_logits"]
    error_loss(logits, torch.ones_like(logits)).backward()
    assert all(p.grad is None for n, p in with_head.named_parameters() if not n.startswith("error_head."))
    assert all(p.grad is not None for p in with_head.error_head.parameters())


def test_error_probability_map_refuses_a_detector_without_the_head():
    with pytest.raises(ValueError, match="model.error_head=true"):
        error_probability_map({"cls_logits": torch.zeros(1, 2, 3, 3)})


def test_the_errors_utility_gives_the_planner_the_heads_map_and_the_training_step_trains_it(compose, smoke_data, tmp_path):
    """utility=errors on the smoke frames, the shipped detector's weights with a fresh error head: at every step the
    planner's map is sigmoid(error_logits) of that step's cloud on the camera grid (ego y flipped), recomputed by
    hand. One training step adds the error loss (logged ``train/error``) to SECOND's, and it equals the BCE against
    the target built from that step's own detections."""
    from lc_active.data.scene import collate_scenes
    from lc_active.lit_module import training_targets
    from lc_active.pretrained import resolve_checkpoint
    from lc_active.train import build

    cfg = compose(["+experiment=smoke", f"data.train_dataset.root={smoke_data}", "model.error_head=true", "utility=errors"], tmp_path)
    datamodule, module, _ = build(cfg)
    state = torch.load(resolve_checkpoint("synthetic_3curtains"), map_location="cpu", weights_only=False)["state_dict"]
    missing, unexpected = module.load_state_dict(state, strict=False)
    assert not unexpected and missing and all(k.startswith("detector.error_head.") for k in missing)
    datamodule.setup("fit")
    scenes = collate_scenes([datamodule.scenes.dataset("val")[i] for i in range(2)])
    steps = datamodule.loop.run(module.detector, scenes.depth, scenes.camera, 2, generator=torch.Generator().manual_seed(0))
    for step in steps[:-1]:
        with torch.no_grad():
            logits = module.detector.eval()(step.points, 2)["error_logits"]
        torch.testing.assert_close(step.utility.double(), torch.sigmoid(logits.double()).flip(-2), atol=1e-6, rtol=0)
        assert not torch.equal(step.utility, step.uncertainty)

    module.detector.train()
    points = steps[-1].points
    outputs = module.detector(points, 2)
    gts = training_targets(scenes.boxes, scenes.names, ("Car",))
    vans = training_targets(scenes.boxes, scenes.names, ("Van",))
    loss = module.error_head_loss(outputs, gts, vans)
    dets = module.detector.predict(outputs)
    target = error_target_map(error_boxes(dets, gts, vans, score_threshold=0.3), module.detector.anchors)
    assert 0 < float(target.sum()) < target.numel()
    torch.testing.assert_close(loss, error_loss(outputs["error_logits"], target))
