"""The class head that scores a cell apart from its car's heading (``class_head="heading"``): by hand and end to end."""

import math

import pytest
import torch

from lc_active.models.second import SECOND
from lc_active.models.second.backbone import AnchorHead, heading_factored_logits
from lc_active.models.second.targets import assign_targets, cell_targets


def test_factored_logits_by_hand():
    # objectness 0 (p = 1/2); heading probabilities 1/4, 3/4: p = (1/2 * 1/3, 1/2) -> logits log(1/5), 0
    got = heading_factored_logits(torch.zeros(1, 1, 1), torch.tensor([0.0, math.log(3.0)]).view(1, 2, 1, 1))
    assert torch.allclose(got.flatten(), torch.tensor([math.log(0.2), 0.0]), atol=1e-6)
    # a sure car (objectness 30): the likeliest heading keeps logit 30, the other scores 1/4 -> logit log(1/3)
    got = heading_factored_logits(torch.full((1, 1, 1), 30.0), torch.tensor([-math.log(4.0), 0.0]).view(1, 2, 1, 1))
    assert torch.isfinite(got).all()
    assert abs(got.flatten()[1].item() - 30.0) < 0.05 and abs(got.flatten()[0].item() - math.log(1 / 3)) < 1e-5
    # equal headings: every anchor scores the objectness
    o = torch.tensor([[[-3.0, 2.0]]])
    assert torch.allclose(heading_factored_logits(o, torch.zeros(1, 4, 1, 2)), o.unsqueeze(1).expand(1, 4, 1, 2), atol=1e-5)


def test_cell_targets_by_hand():
    # two headings, three cells; anchors flattened (R, cells): heading 0 then heading 1
    labels = torch.tensor([[1, 0, -1, 0,
                            1, 0, 0, -1]])
    iou = torch.tensor([[0.62, 0.1, 0.5, 0.0,
                         0.71, 0.2, 0.3, 0.5]])
    cells, heading = cell_targets(labels, iou, 2)
    # cell 0: both positive, heading 1 has the higher IoU; cell 1: all negative; cell 2: one ignored, none positive -> ignored;
    # cell 3: one ignored -> ignored
    assert cells.tolist() == [[1, 0, -1, -1]] and heading.tolist() == [[1, 0, 0, 0]]
    cells, heading = cell_targets(torch.tensor([[0, 1, 1, 0]]), torch.tensor([[0.0, 0.6, 0.9, 0.0]]), 2)
    assert cells.tolist() == [[1, 1]] and heading.tolist() == [[1, 0]]


def test_heading_head_outputs_and_its_loss_trains_the_heading_at_positive_cells_only():
    head = AnchorHead(8, num_anchors_per_loc=2, class_head="heading")
    out = head(torch.randn(2, 8, 5, 6))
    assert out["cls_logits"].shape == (2, 2, 5, 6) and out["objectness_logits"].shape == (2, 5, 6)
    assert out["heading_logits"].shape == (2, 2, 5, 6) and head.conv_cls.out_channels == 1
    with pytest.raises(ValueError, match="class_head"):
        AnchorHead(8, class_head="softmax")

    m = SECOND(point_cloud_range=[0, -10, -3, 20, 10, 1], middle_channels=[8, 16, 16, 16], rpn_filters=16, rpn_layers=1,
               rpn_upsample_filters=16, class_head="heading")
    car = torch.tensor([[10.0, 0.0, -1.0, 3.9, 1.6, 1.56, math.pi / 2]])  # one crossing car
    u = torch.linspace(-1.9, 1.9, 80)
    pts = torch.stack([torch.zeros(80), torch.full((80,), 9.2), u, torch.full((80,), -1.0), torch.ones(80)], 1)
    out = m(pts, 1)
    out["heading_logits"].retain_grad()
    losses = m.loss(out, [car])
    assert {"heading", "cls", "loc", "dir"} <= set(losses) and losses["heading"] > 0
    losses["loss"].backward()
    g = out["heading_logits"].grad.abs().sum(1)[0]  # (NY, NX)
    t = assign_targets(m.anchors.reshape(-1, 7), [car], **m.assign_cfg)
    cells, _ = cell_targets(t["labels"], t["anchor_iou"], 2)
    positive = (cells[0] == 1).view_as(g)
    assert positive.any() and (g[positive] > 0).all() and (g[~positive] == 0).all()
