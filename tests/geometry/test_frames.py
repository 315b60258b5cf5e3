"""Round trips and hand-worked cases for the camera <-> ego and KITTI <-> ego box conversions."""

import math

import torch

from lc_active.geometry.frames import cam_to_ego, ego_to_cam, ego_to_kitti_boxes, kitti_to_ego_boxes, wrap_angle


def test_point_permutation_by_hand():
    # a point 10 m ahead, 2 m right, 1 m below the camera
    cam = torch.tensor([[2.0, 1.0, 10.0, 7.0]])
    ego = cam_to_ego(cam)
    assert torch.equal(ego, torch.tensor([[10.0, -2.0, -1.0, 7.0]]))  # extra channel kept
    assert torch.equal(ego_to_cam(ego), cam)


def test_kitti_box_by_hand():
    # a car 15 m ahead, 1 m right of the camera, on the ground 1.65 m below, heading forward (rotation_y = -pi/2)
    box = kitti_to_ego_boxes(torch.tensor([[1.0, 1.65, 15.0]]), torch.tensor([[1.5, 1.6, 4.2]]), torch.tensor([-math.pi / 2]))
    expected = torch.tensor([[15.0, -1.0, -1.65 + 0.75, 4.2, 1.6, 1.5, 0.0]])
    torch.testing.assert_close(box, expected)
    # heading along camera +x (to the right) is ry = 0 -> ego yaw -pi/2
    box = kitti_to_ego_boxes(torch.tensor([[0.0, 1.0, 5.0]]), torch.tensor([[1.0, 1.0, 2.0]]), torch.tensor([0.0]))
    torch.testing.assert_close(box[0, 6], torch.tensor(-math.pi / 2))


def test_box_round_trips():
    g = torch.Generator().manual_seed(0)
    n = 200
    loc = torch.randn(n, 3, generator=g, dtype=torch.float64) * 10
    hwl = torch.rand(n, 3, generator=g, dtype=torch.float64) * 4 + 0.3
    ry = wrap_angle(torch.rand(n, generator=g, dtype=torch.float64) * 20 - 10)
    ego = kitti_to_ego_boxes(loc, hwl, ry)
    loc2, hwl2, ry2 = ego_to_kitti_boxes(ego)
    torch.testing.assert_close(loc2, loc)
    torch.testing.assert_close(hwl2, hwl)
    torch.testing.assert_close(wrap_angle(ry2 - ry + 1.0), torch.full_like(ry, 1.0))
    ego2 = kitti_to_ego_boxes(loc2, hwl2, ry2)
    torch.testing.assert_close(ego2, ego)


def test_box_centre_is_inside_the_kitti_box():
    """The ego centre, mapped back to the camera, is h/2 above (smaller y than) the KITTI bottom centre."""
    loc, hwl, ry = torch.tensor([[3.0, 1.7, 20.0]]), torch.tensor([[1.5, 1.8, 4.0]]), torch.tensor([0.3])
    ego = kitti_to_ego_boxes(loc, hwl, ry)
    centre_cam = ego_to_cam(ego[:, :3])
    torch.testing.assert_close(centre_cam, torch.tensor([[3.0, 1.7 - 0.75, 20.0]]))
