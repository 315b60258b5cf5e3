"""Rotated BEV / 3D IoU against closed forms and against shapely's polygon clipping."""

import math

import pytest
import torch
from shapely.geometry import Polygon

from lc_active.geometry.iou import (
    bev_and_3d_iou_aligned,
    bev_iou,
    bev_iou_aligned,
    box_corners_bev,
    iou_3d,
    iou_3d_aligned,
)


def random_boxes(n, seed, spread=6.0, dtype=torch.float64):
    g = torch.Generator().manual_seed(seed)
    b = torch.rand(n, 7, generator=g, dtype=dtype)
    b[:, :2] = b[:, :2] * spread + torch.tensor([30.0, -3.0], dtype=dtype)  # clustered, so many overlap
    b[:, 2] = b[:, 2] * 2 - 1
    b[:, 3:6] = b[:, 3:6] * 4 + 0.2
    b[:, 6] = (b[:, 6] * 2 - 1) * math.pi
    return b


def shapely_iou(a, b):
    pa, pb = Polygon(box_corners_bev(a[None])[0].tolist()), Polygon(box_corners_bev(b[None])[0].tolist())
    inter = pa.intersection(pb).area
    return inter, inter / (pa.area + pb.area - inter)


def box(x=30.0, y=-2.0, z=0.5, l=4.0, w=1.8, h=1.5, yaw=0.4):
    return torch.tensor([[x, y, z, l, w, h, yaw]], dtype=torch.float64)


def test_corners_are_counter_clockwise_with_the_right_area():
    b = random_boxes(20, 0)
    c = box_corners_bev(b)
    shoelace = 0.5 * (c[..., 0] * c.roll(-1, 1)[..., 1] - c[..., 1] * c.roll(-1, 1)[..., 0]).sum(1)
    torch.testing.assert_close(shoelace, b[:, 3] * b[:, 4])


@pytest.mark.parametrize("dtype", [torch.float32, torch.float64])
def test_identical_boxes_give_exactly_one(dtype):
    b = random_boxes(50, 1, dtype=dtype)
    b[:, 0] += 40.0  # far from the origin: precision must not depend on position
    assert bev_iou_aligned(b, b).dtype == dtype
    assert torch.all(bev_iou_aligned(b, b) == 1.0)
    assert torch.all(iou_3d_aligned(b, b) == 1.0)
    assert torch.all(torch.diagonal(bev_iou(b, b)) == 1.0)


@pytest.mark.parametrize("yaw", [0.0, 0.4, math.pi / 2, -2.9])
def test_shift_along_the_heading_matches_the_closed_form(yaw):
    l, w, dx = 4.0, 1.8, 1.3
    a = box(l=l, w=w, yaw=yaw)
    b = a.clone()
    b[0, 0] += dx * math.cos(yaw)
    b[0, 1] += dx * math.sin(yaw)
    inter = (l - dx) * w  # the overlap is a (l - dx) x w rectangle
    expected = inter / (2 * l * w - inter)  # 4.914 / 9.486 = 0.518
    assert bev_iou(a, b).item() == pytest.approx(expected, abs=1e-12)
    assert shapely_iou(a[0], b[0])[1] == pytest.approx(expected, abs=1e-12)


def test_vertical_shift_only_changes_3d_iou():
    a, b = box(h=1.5), box(z=0.5 + 0.5, h=1.5)
    assert bev_iou(a, b).item() == pytest.approx(1.0, abs=1e-12)
    # vertical overlap 1.0 of 1.5: IoU = 1.0 / (1.5 + 1.5 - 1.0) = 0.5
    assert iou_3d(a, b).item() == pytest.approx(0.5, abs=1e-12)
    far = box(z=0.5 + 1.6, h=1.5)
    assert iou_3d(a, far).item() == 0.0


def test_rotation_by_90_degrees_equals_swapping_the_axes():
    l, w = 4.0, 1.8
    a = box(l=l, w=w, yaw=0.3)
    rotated = box(l=l, w=w, yaw=0.3 + math.pi / 2)
    swapped = box(l=w, w=l, yaw=0.3)
    # same centre, crossed: the overlap is a w x w square; union = 2 l w - w^2
    expected = w * w / (2 * l * w - w * w)  # 3.24 / 11.16 = 0.2903
    assert bev_iou(a, rotated).item() == pytest.approx(expected, abs=1e-12)
    assert bev_iou(rotated, swapped).item() == pytest.approx(1.0, abs=1e-12)
    assert iou_3d(a, swapped).item() == pytest.approx(expected, abs=1e-12)
    assert bev_iou(a, rotated + torch.tensor([[0, 0, 0, 0, 0, 0, math.pi]], dtype=torch.float64)).item() == (
        pytest.approx(expected, abs=1e-12)
    )


@pytest.mark.parametrize("eps", [1e-4, 1e-7, 1e-10])
def test_near_identical_boxes(eps):
    l, w = 4.0, 1.8
    a = box(l=l, w=w, yaw=0.7)
    shifted = a.clone()
    shifted[0, 0] += eps * math.cos(0.7)
    shifted[0, 1] += eps * math.sin(0.7)
    inter = (l - eps) * w
    assert bev_iou(a, shifted).item() == pytest.approx(inter / (2 * l * w - inter), abs=1e-12)
    turned = a.clone()
    turned[0, 6] += eps
    ref = shapely_iou(a[0], turned[0])[1]
    assert bev_iou(a, turned).item() == pytest.approx(ref, abs=1e-12)
    assert 1 - bev_iou(a, turned).item() < 10 * eps  # continuous at identity
    grown = a.clone()
    grown[0, 3] += eps  # b contains a: IoU = l w / ((l + eps) w)
    assert bev_iou(a, grown).item() == pytest.approx(l / (l + eps), abs=1e-12)


def test_random_pairs_match_shapely():
    a, b = random_boxes(60, 2), random_boxes(50, 3)
    got = bev_iou(a, b)
    assert (got > 0).float().mean() > 0.2  # the test exercises real overlaps
    for i in range(0, 60, 3):
        for j in range(50):
            assert got[i, j].item() == pytest.approx(shapely_iou(a[i], b[j])[1], abs=1e-10)


def test_random_properties_symmetry_range_and_3d_below_bev():
    a, b = random_boxes(80, 4), random_boxes(70, 5)
    ab, ba = bev_iou(a, b), bev_iou(b, a)
    torch.testing.assert_close(ab, ba.T, atol=1e-12, rtol=0)
    assert ab.min() >= 0 and ab.max() <= 1
    b_same_height = b.clone()
    b_same_height[:, 2] = a[:1, 2]
    b_same_height[:, 5] = a[:1, 5]
    a_same_height = a.clone()
    a_same_height[:, 2] = a[:1, 2]
    a_same_height[:, 5] = a[:1, 5]
    # equal heights at the same z: 3D IoU equals BEV IoU; any vertical offset makes it smaller
    torch.testing.assert_close(iou_3d(a_same_height, b_same_height), bev_iou(a, b), atol=1e-12, rtol=0)
    a_height_only = a.clone()
    a_height_only[:, 5] = b[0, 5]
    b_height_only = b.clone()
    b_height_only[:, 5] = b[0, 5]
    assert torch.all(iou_3d(a_height_only, b_height_only) <= bev_iou(a, b) + 1e-12)
    three = iou_3d(a, b)
    assert three.min() >= 0 and three.max() <= 1
    torch.testing.assert_close(three, iou_3d(b, a).T, atol=1e-12, rtol=0)


def test_aligned_variants_equal_the_diagonal():
    a, b = random_boxes(40, 6), random_boxes(40, 7)
    bev, three = bev_and_3d_iou_aligned(a, b)
    torch.testing.assert_close(bev, torch.diagonal(bev_iou(a, b)))
    torch.testing.assert_close(three, torch.diagonal(iou_3d(a, b)))


def test_zero_size_boxes_have_zero_iou_even_with_themselves():
    a = box(l=0.0)
    assert bev_iou(a, a).item() == 0.0 and iou_3d(a, a).item() == 0.0
    flat = box(h=0.0)
    assert bev_iou(flat, flat).item() == 1.0 and iou_3d(flat, flat).item() == 0.0


def test_empty_inputs_give_empty_results():
    assert bev_iou(torch.zeros(0, 7), box()).shape == (0, 1)
    assert iou_3d(box(), torch.zeros(0, 7, dtype=torch.float64)).shape == (1, 0)
    assert bev_iou_aligned(torch.zeros(0, 7), torch.zeros(0, 7)).shape == (0,)


@pytest.mark.parametrize(
    "bad, message",
    [
        (torch.zeros(3, 5), "shape"),
        (torch.zeros(3, 7, dtype=torch.long), "floating"),
        (box(x=float("nan")), "NaN"),
        (box(w=-1.0), "negative"),
    ],
)
def test_bad_boxes_raise_clear_errors(bad, message):
    with pytest.raises(ValueError, match=message):
        bev_iou(bad, box())


def test_aligned_needs_equal_lengths():
    with pytest.raises(ValueError, match="same number"):
        bev_iou_aligned(random_boxes(3, 0), random_boxes(4, 0))


@pytest.mark.skipif(not torch.cuda.is_available(), reason="needs a CUDA device")
def test_cuda_matches_cpu():
    a, b = random_boxes(64, 8, dtype=torch.float32), random_boxes(48, 9, dtype=torch.float32)
    for fn in (bev_iou, iou_3d):
        got = fn(a.cuda(), b.cuda())
        assert got.device.type == "cuda"
        torch.testing.assert_close(got.cpu(), fn(a, b))
