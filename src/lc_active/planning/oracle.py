"""The oracle planner: the exact DP on ground truth, the upper bound of curtain placement.

Every candidate node (ray t, range r_n) of the constraint graph is scored by what a curtain through it would
return on the ground-truth objects of the trained classes, with the simulator's own hit rule:

* a pixel of column t (camera ray t is image column t) is a *visible surface pixel* of object m when its
  depth-map point lies inside m's box (enlarged by ``margin_m`` on every side: depth points lie on the
  surface, i.e. on the box boundary);
* node n of ray t *reaches* object m when at least one of m's visible surface pixels of column t would
  return from a curtain through n: its depth lies in the node's return band (``CurtainSimulator.return_band``:
  the hit model and the intensity threshold) and its row within the curtain's vertical extent and height
  limit at the node's depth (``CurtainSimulator.slope_bounds``);
* the node's utility is ``sum_m w_m reaches(t, n, m) / S_m``, where ``S_m`` is the number of rays on which
  some node reaches m. Each object is worth ``w_m`` however many rays it spans, so the curtain of largest
  utility covers the largest weighted fraction of objects: a far car (a few rays) weighs as much as a near
  one. The weight is the object's lack of curtain evidence, ``w_m = 1 / (1 + n_m)`` with ``n_m`` the curtain
  returns fused so far inside its (grown) box: the first curtain treats every object alike (it is the DP on
  the GT surfaces), each further one goes to the cars the earlier curtains missed (without returns, every
  object weighs 1). The first look's points do not count: the target is what curtains can add.

The exact lexicographic DP (``DPPlanner``) then places the curtain of maximal utility (smoothest among
ties).

**Training mixture.** A detector trained only on oracle curtains can learn a shortcut: its training curtains
return almost only on cars, so "curtain returns here" alone says "car". With ``oracle_fraction < 1`` each
sample's curtain is placed from ground truth with that probability and otherwise by the same DP on the
detector's uncertainty map (the paper's curtain), or by the ``fallback`` planner when one is given (a baseline
trained on the same mixture or schedule towards its own curtains), so returns on walls, medians and the ground
are seen in training too. The scores are computed on the node graph itself, so the oracle is bounded only by the graph (node
spacing along the ray versus the width of the return band), the galvo limits and occlusion: what no
placement on this device could do better. Every other planner is reported against it.
"""

from __future__ import annotations

from typing import Sequence

import torch

from lc_active.geometry.bev import BevGrid
from lc_active.geometry.boxes import points_in_boxes
from lc_active.geometry.frames import cam_to_ego
from lc_active.geometry.iou import bev_iou, iou_3d
from lc_active.planning.dp import DPPlanner
from lc_active.planning.graph import Plan
from lc_active.sensors.curtain import CurtainSimulator, validate_depth
from lc_active.sensors.device import LightCurtainDevice

__all__ = ["OraclePlanner", "ErrorOraclePlanner", "detection_errors", "box_owner", "surface_pixels"]

MATCH_METRICS = ("3d", "bev")
WEIGHTINGS = ("hard", "soft")

# Height (m) given to a false positive's box so that the depth points of its whole bird's-eye footprint fall
# inside it: the curtain's vertical extent and height limit, not the predicted box's z, bound the rows.
_FOOTPRINT_HEIGHT_M = 1.0e4


def box_owner(points: torch.Tensor, boxes: torch.Tensor, margin_m: float = 0.0) -> torch.Tensor:
    """(P,) long: index of the first of the ego boxes (M, 7) that contains each ego point (P, 3), -1 if none
    (boxes grown by ``margin_m``; see ``geometry.boxes.points_in_boxes``)."""
    if boxes.shape[0] == 0:
        return torch.full((points.shape[0],), -1, dtype=torch.long, device=points.device)
    inside = points_in_boxes(points, boxes, margin_m)
    first = torch.where(inside, torch.arange(boxes.shape[0], device=points.device), boxes.shape[0]).amin(1)
    return torch.where(first < boxes.shape[0], first, -1)


def surface_pixels(depth: torch.Tensor, camera, simulator: CurtainSimulator, targets: Sequence[torch.Tensor], margin_m: float
                   ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]:
    """The depth-map pixels on the visible surfaces of target boxes: ``(sample, column, owner, depth)``, each (P,).

    ``depth`` (B, H, W) planar metres seen by ``camera``; ``targets``: B tensors (M_b, 7) ego boxes. A pixel counts when
    its depth is finite, its row lies within the curtain's vertical extent and height limit at its own depth
    (``simulator.slope_bounds``) and its point lies in a box grown by ``margin_m`` (the first such box owns it).
    """
    depth = validate_depth(depth, camera).double()  # +inf where there is no surface
    dev = depth.device
    rays = camera.pixel_rays(device=dev, dtype=torch.float64)  # (H, W, 3) with z = 1
    top, bottom = simulator.slope_bounds(depth, height_limit=True)
    b_idx, v_idx, u_idx = (torch.isfinite(depth) & (rays[..., 1] >= top) & (rays[..., 1] <= bottom)).nonzero(as_tuple=True)
    owner = torch.full((b_idx.numel(),), -1, dtype=torch.long, device=dev)
    for b in range(depth.shape[0]):  # a loop over the samples of a batch; everything inside is vectorised
        mine = (b_idx == b).nonzero(as_tuple=True)[0]
        points = rays[v_idx[mine], u_idx[mine]] * depth[b, v_idx[mine], u_idx[mine]].unsqueeze(1)
        owner[mine] = box_owner(cam_to_ego(points), targets[b].to(dev, torch.float64), margin_m)
    on = owner >= 0
    return b_idx[on], u_idx[on], owner[on], depth[b_idx[on], v_idx[on], u_idx[on]]


class OraclePlanner(DPPlanner):
    """DP on ground-truth node utilities (see module docstring).

    Args:
        device: the light-curtain device (shared with the simulator).
        classes: GT classes whose surfaces the oracle looks for (the detector's trained classes).
        hit_model, intensity_threshold, max_height_m: the simulator's return rule (the configs take them
            from the ``curtain`` group, so oracle and simulator agree).
        margin_m: box enlargement when testing depth points against GT boxes (m).
        oracle_fraction: probability that a sample's curtain is placed from ground truth; otherwise the DP
            on the uncertainty map places it (1 = always the oracle; see "Training mixture").
        fallback: the planner of the curtains not placed from ground truth, built with ``device`` (a planner
            class or partial, as Hydra instantiates ``+planner@planner.fallback=random``); ``None``: the DP.
        **kwargs: the graph and DP arguments of ``GraphPlanner`` (nodes, ranges, tolerance).

    ``plan`` ignores the uncertainty map (it only fixes the batch size and dtype) and needs ``scenes``.
    """

    def __init__(
        self,
        device: LightCurtainDevice,
        classes: Sequence[str] = ("Car",),
        hit_model: str = "original",
        intensity_threshold: float = 50 / 255,
        max_height_m: float = 2.0,
        margin_m: float = 0.1,
        oracle_fraction: float = 1.0,
        fallback=None,
        **kwargs,
    ):
        super().__init__(device, **kwargs)
        if not 0.0 <= oracle_fraction <= 1.0:
            raise ValueError(f"oracle_fraction must be in [0, 1], got {oracle_fraction}")
        self.oracle_fraction = float(oracle_fraction)
        self.fallback = fallback(device=device) if fallback is not None else None
        if isinstance(self.fallback, OraclePlanner):
            raise ValueError("the fallback of a ground-truth planner must place curtains without ground truth "
                             f"(a DP or a baseline), got {type(self.fallback).__name__}")
        self.classes = tuple(classes)
        self.margin_m = float(margin_m)
        self.simulator = CurtainSimulator(device, intensity_threshold, max_height_m, hit_model=hit_model)
        self._bands: dict[torch.device, tuple[torch.Tensor, torch.Tensor]] = {}

    def _node_bands(self, torch_device) -> tuple[torch.Tensor, torch.Tensor]:
        """Per node (T, N) float64: the planar-depth band ``[lo, hi]`` that returns (cached per torch device).
        Both rise with the node index along every ray, which ``node_utilities_from_scenes`` relies on."""
        key = torch.empty(0, device=torch_device).device
        if key not in self._bands:
            lo, hi, _, _ = self.simulator.return_band(self.graph(key).nodes)
            if not (bool((lo.diff(dim=1) >= 0).all()) and bool((hi.diff(dim=1) >= 0).all())):
                raise ValueError("the oracle needs return bands that rise with the node range on every ray")
            self._bands[key] = (lo.contiguous(), hi.contiguous())
        return self._bands[key]

    def node_utilities_from_scenes(self, scenes, cloud: torch.Tensor | None = None) -> torch.Tensor:
        """(B, T, N) float64 node utilities of the batch's ground truth (module docstring).

        ``scenes``: a ``SceneBatch`` (``depth`` (B, H, W) planar metres, ``camera``, per-sample ``boxes``
        (M_b, 7) ego and ``names``); ``cloud``: (P, 5) the curtain returns fused so far (ego), which set the
        weights ``w_m`` (module docstring).
        """
        dev = scenes.depth.device
        targets, weights = [], []
        for b in range(len(scenes)):  # a loop over the samples of a batch; everything inside is vectorised
            boxes = self.gt_boxes(scenes, b, self.classes)
            evidence = torch.zeros(boxes.shape[0], dtype=torch.float64, device=dev)
            if cloud is not None and boxes.shape[0]:
                pts = cloud[cloud[:, 0] == b, 1:4].to(dev, torch.float64)
                evidence = points_in_boxes(pts, boxes, self.margin_m).sum(0).double()
            targets.append(boxes)
            weights.append(1.0 / (1.0 + evidence))
        return self.node_utilities_of_boxes(scenes, targets, weights)

    @staticmethod
    def gt_boxes(scenes, b: int, classes: Sequence[str]) -> torch.Tensor:
        """(M, 7) float64 ego GT boxes of sample ``b`` whose name is in ``classes`` (on the depth's device)."""
        dev = scenes.depth.device
        boxes = scenes.boxes[b].to(dev, torch.float64).reshape(-1, 7)
        keep = torch.tensor([n in classes for n in scenes.names[b]], dtype=torch.bool, device=dev).reshape(-1)
        return boxes[keep]

    def node_utilities_of_boxes(self, scenes, targets: Sequence[torch.Tensor], weights: Sequence[torch.Tensor]) -> torch.Tensor:
        """(B, T, N) float64 node utilities ``sum_m w_m reaches(t, n, m) / S_m`` of target boxes (module docstring).

        ``targets``: B tensors (M_b, 7) float64 ego boxes (grown by ``margin_m``; a depth point belongs to the
        first box that contains it); ``weights``: B tensors (M_b,) float64 ``w_m``. A surface pixel's row is
        judged against the curtain's vertical extent and height limit at the pixel's own depth (the simulator
        uses the curtain's, which differs by less than the return band).
        """
        B, _, W = scenes.depth.shape
        dev = scenes.depth.device
        graph = self.graph(dev)
        if graph.num_rays != W:
            raise ValueError(f"the oracle needs one camera ray per image column: {graph.num_rays} rays, {W} columns")
        b_idx, u_idx, owner, d = surface_pixels(scenes.depth, scenes.camera, self.simulator, targets, self.margin_m)
        M = int(owner.max()) + 1 if owner.numel() else 1
        N = graph.num_nodes
        lo, hi = self._node_bands(dev)  # (W, N)
        # the nodes whose band holds depth d form one interval [first, last] of node indices
        first = torch.searchsorted(hi[u_idx], d.unsqueeze(1), side="left").squeeze(1)
        last = torch.searchsorted(lo[u_idx], d.unsqueeze(1), side="right").squeeze(1) - 1
        hits = torch.zeros(B * W * N * M, dtype=torch.bool, device=dev)
        width = int((last - first).max()) + 1 if d.numel() else 0
        base = (b_idx * W + u_idx) * N
        for j in range(max(width, 0)):  # at most a few nodes per pixel (band width / node spacing)
            n = first + j
            ok = n <= last
            hits[((base[ok] + n[ok]) * M + owner[ok])] = True
        hits = hits.view(B, W, N, M)
        spans = hits.any(2).sum(1).clamp(min=1).double()  # (B, M) rays on which the object can be reached
        w = torch.zeros(B, M, dtype=torch.float64, device=dev)
        for b, wb in enumerate(weights):
            n = min(M, wb.numel())
            w[b, :n] = wb[:n].to(dev, torch.float64)
        return (hits.double() * (w / spans).view(B, 1, 1, M)).sum(-1)  # (B, W, N)

    def target_utilities(self, scenes, cloud=None, detections=None, utilities_map=None, grid=None) -> torch.Tensor:
        """(B, T, N) float64 node utilities this oracle places its curtains on: the GT cars' (its subclass, the
        error oracle, overrides this with the detector's errors). ``utilities_map`` (B, nx, nz) on ``grid``: the
        loop's map, which the GT oracle ignores."""
        return self.node_utilities_from_scenes(scenes, cloud)

    def plan(self, utilities_map: torch.Tensor, grid: BevGrid, generator: torch.Generator | None = None, scenes=None, cloud=None,
             detections=None) -> Plan:
        if scenes is None:
            raise ValueError(
                "the oracle planner places curtains from ground truth and needs the batch's scenes: "
                "call ActivePerception.run(..., scenes=batch) (the training loop and the callbacks do)"
            )
        if len(scenes) != utilities_map.shape[0]:
            raise ValueError(f"{len(scenes)} scenes for {utilities_map.shape[0]} maps")
        from_gt = None
        if self.oracle_fraction < 1.0:
            where = generator.device if generator is not None else utilities_map.device
            from_gt = torch.rand(len(scenes), generator=generator, device=where).to(utilities_map.device) < self.oracle_fraction
            if not bool(from_gt.any()):  # every curtain without ground truth: its utilities are not needed
                return self._plan_without_gt(utilities_map, grid, generator, scenes, cloud, detections)
        utilities = self.target_utilities(scenes, cloud, detections, utilities_map, grid).to(utilities_map.device)
        if from_gt is None or bool(from_gt.all()):
            return self.plan_utilities(utilities, generator)
        if self.fallback is None:  # one DP over the batch: ground-truth rows, and the paper's entropy rows
            entropy = self.utilities(utilities_map, grid).to(utilities.dtype)
            return self.plan_utilities(torch.where(from_gt.view(-1, 1, 1), utilities, entropy), generator)
        gt, other = self.plan_utilities(utilities, generator), self._plan_without_gt(utilities_map, grid, generator, scenes, cloud, detections)
        pick = from_gt.to(gt.profile.device)
        nodes = None if gt.node_indices is None or other.node_indices is None else \
            torch.where(pick.view(-1, 1), gt.node_indices, other.node_indices.to(gt.node_indices.device))
        return Plan(nodes, torch.where(pick.view(-1, 1, 1), gt.profile, other.profile.to(gt.profile)),
                    torch.where(pick, gt.objective.to(torch.float64), other.objective.to(gt.profile.device, torch.float64)),
                    torch.where(pick, gt.feasible, other.feasible.to(pick.device)))

    def _plan_without_gt(self, utilities_map, grid, generator, scenes, cloud, detections) -> Plan:
        """The curtains of the samples not drawn from ground truth: the fallback planner's, or the DP's on the map."""
        if self.fallback is not None:
            return self.fallback.plan(utilities_map, grid, generator=generator, scenes=scenes, cloud=cloud, detections=detections)
        return self.plan_utilities(self.utilities(utilities_map, grid).to(torch.float64), generator)


def detection_errors(
    det_boxes: torch.Tensor,
    det_scores: torch.Tensor,
    gt_boxes: torch.Tensor,
    neutral_boxes: torch.Tensor | None = None,
    score_threshold: float = 0.3,
    match_iou: float = 0.7,
    match_metric: str = "3d",
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """The detector's errors on one sample: which GT cars it misses and which detections are false positives.

    Args:
        det_boxes: (D, 7) ego detections; det_scores: (D,) their scores (only ``score >= score_threshold`` count).
        gt_boxes: (G, 7) ego GT boxes of the detected classes.
        neutral_boxes: (G', 7) ego GT boxes of the neutral classes (``Van`` for ``Car``): a detection on one is
            neither a true nor a false positive (the KITTI rule, ``lc_active.evaluation.kitti``).
        match_iou, match_metric: a detection matches a box when their ``"3d"`` (KITTI ``box3d_overlap``) or
            ``"bev"`` rotated IoU (``lc_active.geometry.iou``) is strictly above ``match_iou`` (the evaluator's
            ``overlap > min_overlap``).
    Returns:
        ``missed`` (G,) bool: no counted detection matches the GT box; ``false_positive`` (D,) bool: the
        detection counts and matches no GT box, neutral ones included; ``matched_score`` (G,) the highest
        score of the counted detections that match each GT box (0 where missed). Matching is not one-to-one
        (a second detection on a matched car is no false positive here; NMS at IoU 0.01 leaves hardly any).
    """
    if match_metric not in MATCH_METRICS:
        raise ValueError(f"match_metric must be one of {MATCH_METRICS}, got {match_metric!r}")
    iou = iou_3d if match_metric == "3d" else bev_iou
    counted = det_scores >= score_threshold
    dets = det_boxes.to(torch.float64)
    gts = gt_boxes.to(dets.device, torch.float64).reshape(-1, 7)
    if neutral_boxes is not None:
        gts_all = torch.cat((gts, neutral_boxes.to(dets.device, torch.float64).reshape(-1, 7)))
    else:
        gts_all = gts
    overlap = iou(dets, gts_all) > match_iou  # (D, G + G')
    match = overlap[:, : gts.shape[0]] & counted.unsqueeze(1)  # (D, G)
    missed = ~match.any(0)
    false_positive = counted & ~overlap.any(1)
    scores = det_scores.to(dets.device, torch.float64).unsqueeze(1).expand_as(match)
    matched_score = torch.where(match, scores, torch.zeros_like(scores)).amax(0) if dets.shape[0] else scores.new_zeros(gts.shape[0])
    return missed, false_positive, matched_score


class ErrorOraclePlanner(OraclePlanner):
    """The exact DP on the detector's current errors, from ground truth: the upper bound that bounds.

    The GT oracle aims only at true cars; a curtain through a false positive is informative too (it returns
    the road or wall behind it: evidence of absence), and the DP on the detector's own uncertainty gains by
    passing through them. This oracle's targets, at every planning step, are the errors of the detections the
    detector made on the cloud the curtain is planned from (``detection_errors``):

    * each **missed GT car** (no detection with score >= ``score_threshold`` at ``match_metric`` IoU >
      ``match_iou``), worth ``missed_weight``, reached through its visible surface pixels with the GT oracle's
      own hit rule (depth points inside its box grown by ``margin_m``, in the node's return band, within the
      curtain's vertical extent and height limit);
    * each **false positive** (a counted detection matching no GT car or neutral GT box), worth
      ``fp_weight``, reached through the depth points (road, wall, whatever is there) inside its bird's-eye
      footprint grown by ``margin_m``, with the same return rule (its predicted height plays no part: the
      curtain's vertical extent does); a false positive hidden behind another surface has no such points and
      no utility (no curtain can see there).

    As in the GT oracle each target's weight is spread over the rays that can reach it (``w_m / S_m`` per
    reaching node), so a curtain's utility is the weighted fraction of the errors it reaches; a depth point in
    several targets belongs to the first (missed cars before false positives). Correctly detected cars have
    no utility. Without errors every node has utility 0 and the DP places its smoothest curtain. No evidence
    weighting: the errors are recomputed from the new detections before every curtain, so a car the last
    curtain made detectable stops being a target.

    ``weighting="soft"`` counts what AP counts beyond hit or miss, the ranking: a detected car is a target
    worth ``missed_weight x (1 - s)`` with ``s`` the highest score of its matching detections (a confident
    true positive is worth nothing more, an unsure one almost a miss), and a false positive of score ``s`` is
    worth ``fp_weight x s`` (the confident ones cost the most precision). ``"hard"`` (default): 1 and 1.

    Args:
        score_threshold: detections below it are not counted (the post-processing threshold of the model
            preset, ``model.score_threshold``: the evaluated detections are exactly those above it).
        match_iou, match_metric: what "detected" means (default: 3D IoU > 0.7, the KITTI Car metric).
        neutral_classes: GT classes whose detections are neither true nor false positives (KITTI: ``Van``).
        missed_weight, fp_weight: the worth of one missed car and of one false positive.
        weighting: ``"hard"`` (each error worth its weight) or ``"soft"`` (scaled by the scores, see above).
        entropy_weight: node utility ``errors + entropy_weight x`` the DP's node utility of the loop's map (the
            entropy, bits): 0 (default) is the pure error oracle, whose curtain lies where the DP's tie-break puts
            it on the rays without errors; a small weight (1e-3: a whole curtain of 1-bit nodes is worth less
            than one error, and one error's node on a ray, >= 1 / S_m with S_m < 1000 rays, more than any entropy
            there) spends those rays as the DP would.
        Others as ``OraclePlanner`` (``oracle_fraction`` mixes these curtains with the DP's in training).

    ``plan`` needs ``scenes`` and ``detections`` (the loop passes both: ``needs_detections``).
    """

    needs_detections = True

    def __init__(
        self,
        device: LightCurtainDevice,
        score_threshold: float = 0.3,
        match_iou: float = 0.7,
        match_metric: str = "3d",
        neutral_classes: Sequence[str] = ("Van",),
        missed_weight: float = 1.0,
        fp_weight: float = 1.0,
        weighting: str = "hard",
        entropy_weight: float = 0.0,
        **kwargs,
    ):
        super().__init__(device, **kwargs)
        if match_metric not in MATCH_METRICS:
            raise ValueError(f"match_metric must be one of {MATCH_METRICS}, got {match_metric!r}")
        if missed_weight < 0 or fp_weight < 0:
            raise ValueError(f"weights must be >= 0, got missed_weight={missed_weight}, fp_weight={fp_weight}")
        if weighting not in WEIGHTINGS:
            raise ValueError(f"weighting must be one of {WEIGHTINGS}, got {weighting!r}")
        if entropy_weight < 0:
            raise ValueError(f"entropy_weight must be >= 0, got {entropy_weight}")
        self.weighting = weighting
        self.entropy_weight = float(entropy_weight)
        self.score_threshold = float(score_threshold)
        self.match_iou = float(match_iou)
        self.match_metric = match_metric
        self.neutral_classes = tuple(neutral_classes)
        self.missed_weight = float(missed_weight)
        self.fp_weight = float(fp_weight)

    def error_targets(self, scenes, detections) -> tuple[list[torch.Tensor], list[torch.Tensor]]:
        """Per sample: target boxes (M_b, 7) float64 ego (missed GT cars, then false positives with their
        footprint's height) and their weights (M_b,) float64 (class docstring)."""
        dev = scenes.depth.device
        targets, weights = [], []
        for b in range(len(scenes)):  # a loop over the samples of a batch; everything inside is vectorised
            gts = self.gt_boxes(scenes, b, self.classes)
            neutral = self.gt_boxes(scenes, b, self.neutral_classes)
            dets = detections[b]["boxes"].to(dev, torch.float64).reshape(-1, 7)
            scores = detections[b]["scores"].to(dev)
            missed, fp, matched = detection_errors(dets, scores, gts, neutral, self.score_threshold, self.match_iou, self.match_metric)
            fps = dets[fp].clone()
            fps[:, 2], fps[:, 5] = 0.0, _FOOTPRINT_HEIGHT_M  # the footprint, at every height
            if self.weighting == "hard":
                cars = gts[missed]
                w_cars = torch.full((cars.shape[0],), self.missed_weight, dtype=torch.float64, device=dev)
                w_fps = torch.full((fps.shape[0],), self.fp_weight, dtype=torch.float64, device=dev)
            else:  # every car, worth its lack of confidence; every FP, worth its confidence
                cars, w_cars = gts, self.missed_weight * (1.0 - matched)
                w_fps = self.fp_weight * scores[fp].to(torch.float64)
            targets.append(torch.cat((cars, fps)))
            weights.append(torch.cat((w_cars, w_fps)))
        return targets, weights

    def node_utilities_from_errors(self, scenes, detections) -> torch.Tensor:
        """(B, T, N) float64 node utilities of the detector's errors (class docstring)."""
        if detections is None:
            raise ValueError(
                "the error oracle aims at the detector's current errors and needs its detections: call "
                "planner.plan(..., scenes=batch, detections=detector.predict(outputs)) (ActivePerception.run does)"
            )
        if len(detections) != len(scenes):
            raise ValueError(f"{len(detections)} detection sets for {len(scenes)} scenes")
        targets, weights = self.error_targets(scenes, detections)
        return self.node_utilities_of_boxes(scenes, targets, weights)

    def target_utilities(self, scenes, cloud=None, detections=None, utilities_map=None, grid=None) -> torch.Tensor:
        errors = self.node_utilities_from_errors(scenes, detections)
        if self.entropy_weight == 0.0:
            return errors
        entropy = self.utilities(utilities_map, grid).to(errors.device, errors.dtype)  # -inf outside the laser FOV
        return errors + self.entropy_weight * entropy
