"""The oracle planner against the simulator (its independent reference) on an analytic street."""

import pytest
import torch

from lc_active.data.scene import Scene, collate_scenes
from lc_active.geometry.camera import PinholeCamera
from lc_active.geometry.boxes import points_in_boxes
from lc_active.planning.oracle import OraclePlanner, box_owner
from lc_active.sensors.analytic_scene import box_street_depth
from lc_active.sensors.curtain import CurtainSimulator
from lc_active.sensors.device import LightCurtainDevice

DEVICE = LightCurtainDevice(PinholeCamera.from_hfov(1242, 375, 81.16352842604304)).scaled(0.25)
CAMERA = DEVICE.camera
HEIGHT = 1.65
FACES = ((-4.0, 12.0, 1.8, 1.5), (3.5, 20.0, 1.8, 1.5), (-2.0, 32.0, 1.8, 1.5))  # (x, z, width, height) camera frame
LENGTH = 4.0


def street_scene(names=("Car", "Car", "Car")) -> Scene:
    """Fronto-parallel box faces on a flat street; each face is the rear of a GT box LENGTH m long."""
    depth = box_street_depth(CAMERA, FACES, HEIGHT, wall_depth_m=60.0).float()
    # ego box: x forward = face depth + half length, y left = -camera x, z up = -(camera y of the centre)
    boxes = torch.tensor([[z + LENGTH / 2, -x, -(HEIGHT - h / 2), LENGTH, w, h, 0.0] for x, z, w, h in FACES])
    m = len(FACES)
    return Scene(depth=depth, camera=CAMERA, boxes=boxes, names=list(names), bbox2d=torch.zeros(m, 4),
                 truncated=torch.zeros(m), occluded=torch.zeros(m, dtype=torch.long), alpha=torch.zeros(m),
                 frame_id="street")


def returns_per_box(sim, depth, profile, boxes):
    """(M,) number of the simulator's returns whose *scene* point lies in each GT box (independent of the oracle)."""
    scene_sim = CurtainSimulator(sim.device, sim.intensity_threshold, sim.max_height_m, "scene", hit_model=sim.hit_model)
    out = scene_sim(depth, profile)
    xyz = out.points[:, 1:4]
    ego = torch.stack((xyz[:, 2], -xyz[:, 0], -xyz[:, 1]), 1)
    owner = box_owner(ego, boxes, 0.1)
    return torch.bincount(owner[owner >= 0], minlength=boxes.shape[0])


def test_points_in_boxes_by_hand():
    boxes = torch.tensor([[10.0, 0.0, 0.0, 4.0, 2.0, 1.5, 0.0], [0.0, 5.0, 0.0, 4.0, 2.0, 1.5, 1.5707963267948966]])
    pts = torch.tensor([[11.9, 0.9, 0.7], [12.1, 0.0, 0.0], [0.9, 5.0, 0.0], [0.0, 6.9, 0.0], [0.0, 7.1, 0.0]])
    # box 1 is turned by 90 deg: its length runs along ego y, its width along ego x
    assert box_owner(pts, boxes).tolist() == [0, -1, 1, 1, -1]
    assert box_owner(pts, boxes, margin_m=0.2).tolist() == [0, 0, 1, 1, 1]
    assert points_in_boxes(pts, boxes).tolist() == [[True, False], [False, False], [False, True], [False, True], [False, False]]


@pytest.mark.parametrize("hit_model", ["original", "sheet"])
def test_node_utilities_match_the_simulator_node_by_node(hit_model):
    """A node has positive utility iff a curtain lighting only that node's ray at that node returns a scene
    point inside a GT car box (the simulator is the brute-force reference)."""
    batch = collate_scenes([street_scene()])
    oracle = OraclePlanner(DEVICE, hit_model=hit_model)
    util = oracle.node_utilities_from_scenes(batch)[0]  # (T, N)
    graph = oracle.graph()
    sim = oracle.simulator
    assert util.shape == graph.nodes.shape[:2]
    rays = [t for t in range(graph.num_rays) if util[t].gt(0).any()][::7][:6]
    assert len(rays) >= 4
    for t in rays:
        N = graph.num_nodes
        profile = torch.full((N, graph.num_rays, 2), float("nan"), dtype=torch.float64)
        profile[:, t] = graph.nodes[t]
        lit = graph.in_fov[t]
        hits = torch.zeros(N, dtype=torch.bool)
        for n in lit.nonzero().flatten().tolist():
            hits[n] = bool(returns_per_box(sim, batch.depth, profile[n : n + 1], batch.boxes[0]).sum() > 0)
        assert torch.equal(util[t][lit] > 0, hits[lit]), t


def test_oracle_curtain_reaches_every_car_and_counts_each_car_once():
    batch = collate_scenes([street_scene()])
    oracle = OraclePlanner(DEVICE)
    plan = oracle.plan(torch.zeros(1, 4, 4), None, scenes=batch)
    assert bool(plan.feasible.all())
    per_box = returns_per_box(oracle.simulator, batch.depth, plan.profile, batch.boxes[0])
    assert bool((per_box > 0).all()), per_box
    # each car is worth 1 in total over the rays that can reach it: the objective is at most the number of cars
    util = oracle.node_utilities_from_scenes(batch)[0]
    assert float(util.amax(1).sum()) == pytest.approx(3.0, abs=1e-9)
    assert 0 < float(plan.objective[0]) <= 3.0 + 1e-9


def test_oracle_ignores_other_classes_and_needs_scenes():
    batch = collate_scenes([street_scene(("Pedestrian", "Car", "Van"))])
    util = OraclePlanner(DEVICE).node_utilities_from_scenes(batch)[0]
    assert float(util.amax(1).sum()) == pytest.approx(1.0, abs=1e-9)  # only the one car
    with pytest.raises(ValueError, match="needs the batch's scenes"):
        OraclePlanner(DEVICE).plan(torch.zeros(1, 4, 4), None)


def test_each_car_is_weighted_by_its_lack_of_evidence():
    """w_m = 1 / (1 + curtain returns already on car m): 9 returns on the first car make it worth 0.1."""
    batch = collate_scenes([street_scene()])
    box = batch.boxes[0][0]
    cloud = torch.cat((torch.zeros(9, 1), box[:3].expand(9, 3) + 0.05 * torch.arange(9.0).unsqueeze(1), torch.ones(9, 1)), 1)
    oracle = OraclePlanner(DEVICE)
    util = oracle.node_utilities_from_scenes(batch, cloud)[0]
    assert float(util.amax(1).sum()) == pytest.approx(0.1 + 1.0 + 1.0, abs=1e-9)
    plan = oracle.plan(torch.zeros(1, 4, 4), None, scenes=batch, cloud=cloud)
    per_box = returns_per_box(oracle.simulator, batch.depth, plan.profile, batch.boxes[0])
    assert bool((per_box[1:] > 0).all())


def test_oracle_fraction_mixes_gt_curtains_with_the_dp_on_the_uncertainty_map():
    """oracle_fraction = 0 is exactly the DP on the map; 1 the oracle; in between, per sample, one or the other."""
    from lc_active.planning.dp import DPPlanner
    from lc_active.geometry.bev import BevGrid

    batch = collate_scenes([street_scene()] * 8)
    grid = BevGrid(x0=-20.0, z0=0.0, dx=0.5, dz=0.5, nx=80, nz=100)
    maps = torch.rand(8, 80, 100, generator=torch.Generator().manual_seed(0))
    dp = DPPlanner(DEVICE).plan(maps, grid).node_indices
    gt = OraclePlanner(DEVICE).plan(maps, grid, scenes=batch).node_indices
    none = OraclePlanner(DEVICE, oracle_fraction=0.0).plan(maps, grid, scenes=batch).node_indices
    assert torch.equal(none, dp) and not torch.equal(gt, dp)
    mixed = OraclePlanner(DEVICE, oracle_fraction=0.5).plan(maps, grid, generator=torch.Generator().manual_seed(3), scenes=batch).node_indices
    from_gt = [torch.equal(mixed[b], gt[b]) for b in range(8)]
    from_dp = [torch.equal(mixed[b], dp[b]) for b in range(8)]
    assert all(a or b for a, b in zip(from_gt, from_dp)) and any(from_gt) and any(from_dp)
    with pytest.raises(ValueError, match="oracle_fraction"):
        OraclePlanner(DEVICE, oracle_fraction=1.5)


def test_a_fallback_planner_places_the_curtains_not_drawn_from_ground_truth():
    """With a fallback (a baseline trained on the schedule towards its own curtains), the samples not drawn from ground
    truth get exactly the fallback's curtain, the others the oracle's; an oracle as fallback is refused."""
    from functools import partial

    from lc_active.geometry.bev import BevGrid
    from lc_active.planning.baselines import FixedDepthPlanner

    batch = collate_scenes([street_scene()] * 8)
    grid = BevGrid(x0=-20.0, z0=0.0, dx=0.5, dz=0.5, nx=80, nz=100)
    maps = torch.rand(8, 80, 100, generator=torch.Generator().manual_seed(0))
    fixed = FixedDepthPlanner(DEVICE, 15.0).plan(maps, grid).profile
    gt = OraclePlanner(DEVICE).plan(maps, grid, scenes=batch).profile
    fallback = partial(FixedDepthPlanner, depth_m=15.0)
    same = lambda a, b: torch.equal(torch.nan_to_num(a, nan=-1.0), torch.nan_to_num(b, nan=-1.0))  # noqa: E731  dark rays are NaN
    none = OraclePlanner(DEVICE, oracle_fraction=0.0, fallback=fallback).plan(maps, grid, scenes=batch)
    assert same(none.profile, fixed) and not same(gt, fixed)
    mixed = OraclePlanner(DEVICE, oracle_fraction=0.5, fallback=fallback).plan(
        maps, grid, generator=torch.Generator().manual_seed(3), scenes=batch)
    from_gt = [same(mixed.profile[b], gt[b]) for b in range(8)]
    from_fixed = [same(mixed.profile[b], fixed[b]) for b in range(8)]
    assert all(a != b for a, b in zip(from_gt, from_fixed)) and any(from_gt) and any(from_fixed)
    assert mixed.node_indices is None and bool(mixed.feasible.all())
    with pytest.raises(ValueError, match="fallback"):
        OraclePlanner(DEVICE, fallback=OraclePlanner)


def test_the_sweep_title_names_what_placed_the_curtains_not_drawn_from_ground_truth():
    """A run's title tells the baselines apart: the fixed depths by their depth, the greedy walks by their ties."""
    from functools import partial

    from lc_active.callbacks.labels import planner_label
    from lc_active.planning.baselines import FixedDepthPlanner, GreedyPlanner

    def label(share, fallback=None):
        return planner_label("oracle", OraclePlanner(DEVICE, oracle_fraction=share, fallback=fallback))

    assert label(1.0) == "oracle"
    assert label(0.25) == "oracle (ground-truth share 0.25, the rest by the DP on the map)"
    assert label(0.0, partial(FixedDepthPlanner, depth_m=15.0)) == \
        "oracle (ground-truth share 0.00, the rest by FixedDepthPlanner at 15 m)"
    assert label(0.0, partial(GreedyPlanner, ties="minvel")) == \
        "oracle (ground-truth share 0.00, the rest by GreedyPlanner (ties: minvel))"
