"""The sense-detect-plan loop, batched on the device of the depth maps.

    single-beam (or N-beam) LiDAR -> points
    for step k = 0..K:
        detector(points) -> detections_k, per-anchor scores -> entropy map (bits, camera xz)
        if k < K: planner(map) -> curtain profile; simulator(depth, profile) -> returns; points += returns

Point clouds travel as one tensor ``(P, 5)`` with rows ``(batch_index, x, y, z, feature)`` in the **ego**
frame (the detector's input convention); ``feature`` is the paper's intensity channel (LiDAR 1.0, curtain
returns their intensity in [threshold, 1], or 1.0 with ``return_feature="one"``), which tells the detector
where a point came from (a cue that can become a shortcut: see ``results/regime.md``).

The same loop serves online curtain generation during training (per-sample curtain counts), the curtain
sweep at evaluation, and the timing study (per-stage wall times).
"""

from __future__ import annotations

import time
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any

import torch
from hydra.utils import instantiate

from lc_active.calibration import apply_calibration, as_calibration
from lc_active.error_map import error_probability_map
from lc_active.geometry.bev import BevGrid
from lc_active.geometry.frames import cam_to_ego
from lc_active.planning.factory import make_planner
from lc_active.sensors.curtain import CurtainSimulator
from lc_active.sensors.noise import CurtainNoise
from lc_active.uncertainty import anchor_map_to_camera_grid, probability_map, uncertainty_map
from lc_active.visibility import load_prior_map, sensed_by_curtains, unobserved_share, visibility_utility

__all__ = ["ActivePerception", "Step", "STAGES", "build_loop"]

STAGES = ("lidar", "detector", "uncertainty", "planning", "curtain")
UTILITIES = ("entropy", "visibility", "probability", "errors")


@dataclass
class Step:
    """What the loop saw and did at step k (after k curtains).

    Attributes:
        points: (P, 5) the cloud the detector saw (ego frame, see module docstring).
        detections: B dicts ``boxes`` (D, 7) ego and ``scores`` (D,) (only when detections are requested).
        uncertainty: (B, nx, nz) entropy map in bits on ``grid`` (None at the last step); with a
            ``calibration`` the entropy of the calibrated probabilities (``lc_active.calibration``).
        utility: (B, nx, nz) the map the planner was given: ``uncertainty`` itself, with
            ``utility="visibility"`` the visibility-aware utility (``lc_active.visibility``), with
            ``utility="probability"`` the car probabilities (``lc_active.uncertainty.probability_map``), with
            ``utility="errors"`` the error head's map (``lc_active.error_map.error_probability_map``).
        grid: the map's ``BevGrid`` (camera xz).
        profile: (B, T, 2) the curtain placed from this step's map (None at the last step).
        feasible: (B,) bool, whether that curtain satisfied the device limits.
        num_returns: (B,) long, curtain returns fused after this step.
        timings: seconds per stage spent at this step (``STAGES``).
    """

    points: torch.Tensor
    detections: list[dict[str, torch.Tensor]] | None = None
    uncertainty: torch.Tensor | None = None
    utility: torch.Tensor | None = None
    grid: BevGrid | None = None
    profile: torch.Tensor | None = None
    feasible: torch.Tensor | None = None
    num_returns: torch.Tensor | None = None
    timings: dict[str, float] = field(default_factory=dict)


class ActivePerception:
    """The active-perception loop (see module docstring).

    Args:
        lidar: the initial sensor, ``lidar(depth (B,H,W), camera) -> (P, 5)`` camera-frame points.
        simulator: the light-curtain simulator (it carries the device the planner must also use).
        planner: any planner with ``plan(map (B,nx,nz), grid, generator, scenes, cloud, detections) -> Plan``
            (``Plan.profile``; ``lc_active.planning.graph.Planner``).
        noise: optional curtain-return noise.
        uncertainty_reduce: how entropy is aggregated over anchor rotations, ``"mean"`` (paper) or ``"max"``.
        utility: what the planner maximises: ``"entropy"`` (the paper), ``"visibility"`` (entropy, and the
            prior's entropy in cells no sensor has observed; see ``lc_active.visibility``) or ``"probability"``
            (the detector's car probability itself, ``lc_active.uncertainty.probability_map``: curtains go where
            cars are likely, sure or not, rather than where the detector is unsure) or ``"errors"`` (the
            probability that a cell holds one of the detector's own errors, from its error head,
            ``lc_active.error_map``; the detector needs ``error_head=True``).
        prior_occupancy: p0 of the visibility utility (required with ``utility="visibility"``): a number, or the
            path of a prior map ``p0(cell)`` (``lc_active.visibility.load_prior_map``).
        beam_visibility: what a LiDAR beam observes for the visibility utility: ``"column"`` (every cell it
            crosses, whole) or ``"slab"`` (only objects taller than the beam's height above the ground there;
            needs the scenes' ground planes, :attr:`lc_active.data.scene.Scene.ground`).
        object_height_m: (lo, hi) the heights of the objects the planner looks for, uniform (``"slab"`` only).
        occlusion: with ``"slab"``, cells behind a LiDAR return count as nothing left to gain (a curtain there
            would see the returning surface instead) rather than unobserved.
        curtain_memory: the cells an earlier curtain of this frame passed through are worth nothing to the next
            one (sensing them again repeats a measurement already made) instead of their entropy (the paper).
        return_feature: the feature channel of fused curtain returns: ``"intensity"`` (the paper) or
            ``"one"`` (1.0, as LiDAR points; an ablation of how returns enter the detector).
        calibration: ``None`` (the paper: the map is the entropy of ``sigmoid(logit)``) or ``{scale, bias}``
            (or a pair): the planner's map is the entropy of ``sigmoid(scale * logit + bias)`` (Platt scaling,
            ``lc_active.calibration``); the detections and their scores are not changed.
    """

    def __init__(
        self,
        lidar,
        simulator: CurtainSimulator,
        planner,
        noise: CurtainNoise | None = None,
        uncertainty_reduce: str = "mean",
        utility: str = "entropy",
        prior_occupancy: float | str | None = None,
        return_feature: str = "intensity",
        calibration=None,
        beam_visibility: str = "column",
        object_height_m: tuple[float, float] = (1.38, 1.75),
        occlusion: bool = False,
        curtain_memory: bool = False,
    ) -> None:
        if return_feature not in ("intensity", "one"):
            raise ValueError(f"return_feature must be 'intensity' or 'one', got {return_feature!r}")
        if utility not in UTILITIES:
            raise ValueError(f"utility must be one of {UTILITIES}, got {utility!r}")
        if utility == "visibility" and prior_occupancy is None:
            raise ValueError("utility='visibility' needs prior_occupancy (the prior chance that a map cell holds an object)")
        if beam_visibility not in ("column", "slab"):
            raise ValueError(f"beam_visibility must be 'column' or 'slab', got {beam_visibility!r}")
        self.lidar = lidar
        self.simulator = simulator
        self.planner = planner
        self.noise = noise
        self.uncertainty_reduce = uncertainty_reduce
        self.utility = utility
        self.prior_occupancy = load_prior_map(prior_occupancy) if isinstance(prior_occupancy, str) else prior_occupancy
        self.return_feature = return_feature
        self.calibration = as_calibration(calibration)
        self.beam_visibility = beam_visibility
        self.object_height_m = tuple(float(h) for h in object_height_m)
        self.occlusion = bool(occlusion)
        self.curtain_memory = bool(curtain_memory)

    @property
    def device_model(self):
        """The light-curtain device shared by planner and simulator."""
        return self.simulator.device

    def check_camera(self, camera) -> None:
        """Raise if the scenes' camera is not the one the light-curtain device was built for."""
        mine = self.device_model.camera
        fields = ("width", "height", "fx", "fy", "cx", "cy")
        if any(abs(getattr(mine, f) - getattr(camera, f)) > 1e-6 * max(1.0, abs(getattr(mine, f))) for f in fields):
            raise ValueError(
                f"the scenes' camera {camera} differs from the light-curtain device's camera {mine}; "
                "pick the sensor preset that matches the dataset (e.g. sensor=vkitti_half for the synthetic "
                "default, sensor=vkitti for Virtual KITTI, sensor=synthia for SYNTHIA)"
            )

    @staticmethod
    @contextmanager
    def _timer(timings: dict[str, float], stage: str, sync: bool):
        if sync:
            torch.cuda.synchronize()
        start = time.perf_counter()
        yield
        if sync:
            torch.cuda.synchronize()
        timings[stage] = timings.get(stage, 0.0) + time.perf_counter() - start

    def initial_points(self, depth: torch.Tensor, camera) -> torch.Tensor:
        """(P, 5) ego-frame LiDAR points for depth maps (B, H, W) seen by ``camera`` (checked against the device)."""
        self.check_camera(camera)
        pts = self.lidar(depth, camera)
        return torch.cat((pts[:, :1], cam_to_ego(pts[:, 1:])), dim=1)

    @torch.no_grad()
    def run(
        self,
        detector,
        depth: torch.Tensor,
        camera,
        num_curtains: int | torch.Tensor,
        detect_every_step: bool = True,
        generator: torch.Generator | None = None,
        planner=None,
        noise: CurtainNoise | None | str = "default",
        scenes=None,
    ) -> list[Step]:
        """Run the loop on a batch.

        Args:
            detector: a ``SECOND``-like module (``forward(points, batch_size)``, ``predict``, ``anchors``);
                it is run in eval mode (BatchNorm running statistics) and restored to its mode afterwards.
            depth: (B, H, W) planar depth maps (m) on the compute device.
            camera: the depth maps' ``PinholeCamera`` (must match the device's).
            num_curtains: K for all samples, or (B,) per-sample counts (training: k ~ U{0..K}); the loop runs
                max(k) curtains and sample b stops fusing returns after its own k_b.
            detect_every_step: decode detections at every step (evaluation), or only return clouds (training).
            generator: random source for random planners and noise.
            planner, noise: override the loop's planner / noise for this call (``noise=None`` = no noise).
            scenes: the batch's ``SceneBatch`` (``depth`` must be its depth), handed to the planner; only
                planners that use ground truth (the oracles) and the slab visibility (its ground planes) need it.
                The planner also gets the step's detections (decoded for it when ``detect_every_step`` is False
                and it ``needs_detections``).
        Returns:
            K_max + 1 ``Step`` records; ``steps[k].points`` is the cloud after k curtains, and for per-sample
            counts ``steps[-1].points`` holds, for every sample b, its cloud after exactly k_b curtains.
        """
        planner = planner or self.planner
        noise = self.noise if noise == "default" else noise
        batch = depth.shape[0]
        counts = torch.as_tensor(num_curtains, device=depth.device).long().expand(batch)
        k_max = int(counts.max()) if batch else 0
        sync = depth.is_cuda
        was_training = detector.training
        detector.eval()
        try:
            timings: dict[str, float] = {}
            with self._timer(timings, "lidar", sync):
                points = self.initial_points(depth, camera)
            lidar_points, executed = points, []  # what the visibility utility counts as observed
            slab = self._slab(scenes, depth) if self.utility == "visibility" and self.beam_visibility == "slab" else {}
            steps = []
            for k in range(k_max + 1):
                step = Step(points=points, timings=timings)
                last = k == k_max
                if last and not detect_every_step:
                    steps.append(step)
                    break
                with self._timer(timings, "detector", sync):
                    outputs = detector(points, batch)
                    if detect_every_step:
                        step.detections = detector.predict(outputs)
                    # a planner that aims at the detector's errors (the error oracle) needs them at every plan
                    detections = step.detections
                    if detections is None and not last and getattr(planner, "needs_detections", False):
                        detections = detector.predict(outputs)
                if not last:
                    with self._timer(timings, "uncertainty", sync):
                        logits = apply_calibration(outputs["cls_logits"], self.calibration)  # the planner's map only
                        step.uncertainty, step.grid = uncertainty_map(logits, detector.anchors, self.uncertainty_reduce)
                        step.utility = step.uncertainty
                        if self.utility == "probability":
                            step.utility = anchor_map_to_camera_grid(probability_map(logits, self.uncertainty_reduce), detector.anchors)[0]
                        elif self.utility == "errors":
                            step.utility = anchor_map_to_camera_grid(error_probability_map(outputs), detector.anchors)[0]
                        elif self.utility == "visibility":
                            unseen = unobserved_share(lidar_points, batch, step.grid, executed, **slab)
                            step.utility = visibility_utility(step.uncertainty, unseen, self.prior_occupancy)
                        if self.curtain_memory and executed:
                            step.utility = step.utility.masked_fill(sensed_by_curtains(batch, step.grid, executed, depth.device), 0.0)
                    with self._timer(timings, "planning", sync):
                        plan = planner.plan(step.utility, step.grid, generator=generator, scenes=scenes,
                                            cloud=points[lidar_points.shape[0]:],  # the curtain returns so far
                                            detections=detections)
                        step.profile, step.feasible = plan.profile, plan.feasible
                    with self._timer(timings, "curtain", sync):
                        returns = self.simulator(depth, step.profile)
                        executed.append(returns.executed_profile)
                        if noise is not None:
                            returns = noise(returns, self.simulator, generator)
                        new = returns.points
                        new = new[counts[new[:, 0].long()] > k]  # samples that already have their k_b curtains
                        step.num_returns = torch.bincount(new[:, 0].long(), minlength=batch)
                        feature = new[:, 4:5] if self.return_feature == "intensity" else torch.ones_like(new[:, 4:5])
                        new = torch.cat((new[:, :1], cam_to_ego(new[:, 1:4]), feature), dim=1)
                        points = torch.cat((points, new.to(points.dtype)))
                steps.append(step)
                timings = {}
            return steps
        finally:
            detector.train(was_training)

    def _slab(self, scenes, depth: torch.Tensor) -> dict:
        """The slab model's arguments of :func:`unobserved_share` (ego-frame ground planes, the LiDAR's origin)."""
        if scenes is None or scenes.ground is None:
            raise ValueError("beam_visibility='slab' needs the scenes' ground planes: pass scenes= to run() and read "
                             "a dataset that has them (VKittiDataset(ground_up_axis=...), as conf/data/synthetic.yaml "
                             "does), or use beam_visibility='column'")  # fmt: skip
        ground = scenes.ground.to(device=depth.device, dtype=torch.float64)
        origin = cam_to_ego(torch.tensor([0.0, float(getattr(self.lidar, "origin_y_m", 0.0)), 0.0], dtype=torch.float64))
        return dict(ground=torch.cat((cam_to_ego(ground[:, :3]), ground[:, 3:]), dim=1), object_height_m=self.object_height_m,
                    lidar_origin=tuple(origin.tolist()), occlusion=self.occlusion)  # fmt: skip


def build_loop(cfg: Any, planner_cfg: Any | None = None) -> ActivePerception:
    """The loop a run's configuration describes: LiDAR + curtain simulator + planner sharing one light-curtain
    device, with the run's noise, utility, prior, return feature and calibration (``cfg``: a composed
    configuration of :mod:`lc_active.train`, or a shipped model's ``record["run"]``; ``planner_cfg`` replaces
    its ``planner`` group). It lives here, below the entry points, so that :mod:`lc_active.pretrained` and the
    demo build a shipped model's loop without importing :mod:`lc_active.train`."""
    device = instantiate(cfg.sensor)
    simulator = CurtainSimulator(device, **cfg.curtain)
    planner = make_planner(planner_cfg if planner_cfg is not None else cfg.planner, device)
    noise = CurtainNoise.preset(cfg.noise) if cfg.noise else None
    return ActivePerception(instantiate(cfg.lidar), simulator, planner, noise, cfg.uncertainty_reduce,
                            cfg.get("utility") or "entropy", cfg.get("prior_occupancy"),
                            cfg.get("return_feature") or "intensity", cfg.get("calibration"),
                            cfg.get("beam_visibility") or "column", tuple(cfg.get("object_height_m") or (1.38, 1.75)),
                            bool(cfg.get("occlusion")), bool(cfg.get("curtain_memory")))
