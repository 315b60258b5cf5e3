"""Curtain sweep: KITTI AP after 0..K curtains (the paper's Table 1 / Fig. 7), optionally with noise.

On every validation / test batch the callback runs the active-perception loop with the module's current
detector for K curtains and converts the detections of each step to KITTI annotations. At the end of the
epoch the annotations of all ranks are gathered (each frame exactly once, by frame id, so padding added by
a distributed sampler is not counted twice), evaluated per step and logged as
``{stage}/{name}/k{k}/{metric}/{difficulty}/iou{thr}/{R11|R40}`` by rank zero, which alone evaluates and writes
``{name}_{stage}.csv`` (one row per k), ``{name}_{stage}.md`` (the paper-style table) and
``{name}_{stage}.png`` (AP vs number of curtains) into the output directory; their titles name the weights
(checkpoint run and step), the planner and the noise (:func:`lc_active.callbacks.labels.run_title`). A run
stopped mid-epoch (SIGTERM, Ctrl-C) writes the frames it finished as ``{name}_{stage}_partial.{csv,md,png}``.

2D boxes are converted to the dataset's native pixels (``SceneBatch.image_scale``), so KITTI's difficulty
heights are judged as on 1242x375 images whatever the rendering resolution. With ``export_kitti`` the
annotations are also written as KITTI label folders (:mod:`lc_active.evaluation.kitti_labels`)::

    {output_dir}/{name}_{stage}_kitti/gt/000000.txt ...     ground truth (15 columns), written once per evaluation
    {output_dir}/{name}_{stage}_kitti/k0/000000.txt ...     detections after 0 curtains (16 columns with the score)
    {output_dir}/{name}_{stage}_kitti/k1/ ...               ... after 1 curtain, up to k{num_curtains}
    {output_dir}/{name}_{stage}_kitti/frame_ids.txt         line i: the frame id of file {i:06d}.txt

numbered in frame-id order, 2D boxes in native pixels (score them with
``python -m lc_active.evaluation.kitti .../gt .../k0 .../k1 ...``; no ``--scale`` needed).
"""

from __future__ import annotations

import csv
import shutil
import textwrap
from pathlib import Path

import lightning as L
import torch
import torch.distributed as dist

from lc_active.callbacks.labels import planner_label, run_title
from lc_active.evaluation.kitti import counted_gt, evaluate, kitti_records
from lc_active.evaluation.kitti_labels import write_label_folder
from lc_active.sensors.noise import CurtainNoise

__all__ = ["CurtainSweep", "output_dir", "gather_unique", "kitti_records"]  # kitti_records: from evaluation.kitti

HEADLINE = ("3d/moderate/iou0.5/R11", "3d/moderate/iou0.7/R11", "bev/moderate/iou0.5/R11", "bev/moderate/iou0.7/R11")


def output_dir(trainer: L.Trainer) -> Path:
    """Where callbacks write files: the trainer's root dir (Hydra's run dir in our entry points)."""
    path = Path(trainer.default_root_dir)
    path.mkdir(parents=True, exist_ok=True)
    return path


def gather_unique(records: list[tuple[str, object]]) -> list[tuple[str, object]]:
    """Gather (frame_id, payload) records from all ranks; keep one per frame id, sorted by id."""
    if dist.is_available() and dist.is_initialized() and dist.get_world_size() > 1:
        parts: list = [None] * dist.get_world_size()
        dist.all_gather_object(parts, records)
        records = [r for part in parts for r in part]
    unique = {}
    for frame_id, payload in records:
        unique.setdefault(frame_id, payload)
    return sorted(unique.items())


class CurtainSweep(L.Callback):
    """AP after 0..``num_curtains`` curtains.

    Args:
        num_curtains: K_eval (paper: 10 for the generalisation study, 3 otherwise).
        name: metric prefix and file stem (e.g. ``"sweep"``, ``"noise10"``).
        noise: a noise preset name (``"paper10"``), a ``CurtainNoise``, or None.
        classes: evaluated classes (one class: metric keys without a class prefix, as logged).
        seed: random source for random planners and noise (fixed, so evaluation is repeatable).
        stages: ``"validate"`` and/or ``"test"``.
        export_kitti: also write the GT and the detections of every step as KITTI label folders
            (``{name}_{stage}_kitti/``, see the module docstring), replaced at every evaluation.
        planner: the planner's name, for titles (the configs pass the planner group's choice).
    """

    def __init__(self, num_curtains: int = 10, name: str = "sweep", noise=None, classes=("Car",), seed: int = 0,
                 stages=("validate", "test"), export_kitti: bool = False, planner: str | None = None) -> None:
        self.num_curtains = num_curtains
        self.name = name
        self.noise = CurtainNoise.preset(noise) if isinstance(noise, str) else noise
        self.classes = tuple(classes)
        self.seed = seed
        self.stages = tuple(stages)
        self.export_kitti = bool(export_kitti)
        self.planner = planner
        self._stage: str | None = None  # the stage being collected
        self.results: dict[str, list[dict[str, float]]] = {}
        self._records: list[tuple[str, object]] = []
        self._generator: torch.Generator | None = None

    # ------------------------------------------------------------------ collection
    def _start(self, pl_module) -> None:
        self._records = []
        self._generator = torch.Generator(device=pl_module.device).manual_seed(self.seed + pl_module.global_rank)

    def _collect(self, trainer, pl_module, batch) -> None:
        loop = trainer.datamodule.loop
        scenes = batch.scenes
        steps = loop.run(pl_module.detector, scenes.depth, scenes.camera, self.num_curtains, generator=self._generator, noise=self.noise,
                         scenes=scenes)
        self._records += kitti_records(scenes, steps)

    def on_validation_epoch_start(self, trainer, pl_module):
        if "validate" in self.stages and not trainer.sanity_checking:
            self._start(pl_module)
            self._stage = "val"

    def on_test_epoch_start(self, trainer, pl_module):
        if "test" in self.stages:
            self._start(pl_module)
            self._stage = "test"

    def on_validation_batch_end(self, trainer, pl_module, outputs, batch, batch_idx, dataloader_idx=0):
        if "validate" in self.stages and not trainer.sanity_checking:
            self._collect(trainer, pl_module, batch)

    def on_test_batch_end(self, trainer, pl_module, outputs, batch, batch_idx, dataloader_idx=0):
        if "test" in self.stages:
            self._collect(trainer, pl_module, batch)

    # ------------------------------------------------------------------ evaluation
    def _evaluate(self, records) -> tuple[list, list[dict[str, float]]]:
        gts = [gt for _, (gt, _) in records]
        return gts, [evaluate(gts, [dts[k] for _, (_, dts) in records], classes=self.classes) for k in range(self.num_curtains + 1)]

    def _finish(self, trainer, pl_module, stage: str) -> None:
        records = gather_unique(self._records)  # a collective: every rank takes part
        self._records, self._stage = [], None
        if not records or not trainer.is_global_zero:
            return
        gts, per_step = self._evaluate(records)
        self.results[stage] = per_step
        for k, res in enumerate(per_step):
            for key in HEADLINE:
                pl_module.log(f"{stage}/{self.name}/k{k}/{key}", res[key], rank_zero_only=True)
        self._write(trainer, stage, per_step, len(records), counted_gt(gts, self.classes))
        if self.export_kitti:
            self._export(output_dir(trainer) / f"{self.name}_{stage}_kitti", records)

    def _export(self, root: Path, records: list[tuple[str, object]]) -> None:
        """Write the records (sorted by frame id) as KITTI label folders under ``root`` (replaced)."""
        if root.exists():
            shutil.rmtree(root)
        names = [f"{i:06d}" for i in range(len(records))]
        write_label_folder(root / "gt", names, [gt for _, (gt, _) in records])
        for k in range(self.num_curtains + 1):
            write_label_folder(root / f"k{k}", names, [dts[k] for _, (_, dts) in records])
        (root / "frame_ids.txt").write_text("".join(f"{frame_id}\n" for frame_id, _ in records))

    def on_exception(self, trainer, pl_module, exception) -> None:
        """Stopped mid-epoch: evaluate the frames finished so far and write ``{name}_{stage}_partial.*``
        (rank zero's frames only: no collective, the other ranks may be gone)."""
        stage, self._stage = self._stage, None
        if stage is None or not self._records or not trainer.is_global_zero:
            return
        records = sorted(dict(reversed(self._records)).items())
        gts, per_step = self._evaluate(records)
        self._write(trainer, stage, per_step, len(records), counted_gt(gts, self.classes), partial=True)

    def _write(self, trainer, stage: str, per_step: list[dict[str, float]], num_frames: int,
               counts: dict[str, int] | None = None, partial: bool = False) -> None:
        out = output_dir(trainer)
        stem = out / f"{self.name}_{stage}{'_partial' if partial else ''}"
        keys = sorted(per_step[0])
        with open(stem.with_suffix(".csv"), "w", newline="") as f:
            writer = csv.writer(f)
            writer.writerow(["curtains", *keys])
            for k, res in enumerate(per_step):
                writer.writerow([k, *(f"{res[key]:.4f}" for key in keys)])
        what = f"{self.name} ({stage}, {num_frames} frames{', INTERRUPTED: only the frames finished' if partial else ''})"
        label = run_title(trainer, planner_label(self.planner, trainer.datamodule.loop.planner) if self.planner else None, self.noise)
        table = sweep_table(per_step, title=f"{what}: {label}")
        if counts:
            table += "\n\ncounted GT (2D heights at native resolution): " + ", ".join(f"{k} {v}" for k, v in counts.items())
        stem.with_suffix(".md").write_text(table + "\n")
        plot_sweep(per_step, stem.with_suffix(".png"), title=f"{what}\n{textwrap.fill(label, 64)}")
        print("\n" + table, flush=True)

    def on_validation_epoch_end(self, trainer, pl_module):
        if "validate" in self.stages and not trainer.sanity_checking:
            self._finish(trainer, pl_module, "val")

    def on_test_epoch_end(self, trainer, pl_module):
        if "test" in self.stages:
            self._finish(trainer, pl_module, "test")


def sweep_table(per_step: list[dict[str, float]], title: str = "") -> str:
    """Markdown table: one row per number of curtains, the paper's columns (moderate, R11) plus R40."""
    cols = [("3D@0.5", "3d/moderate/iou0.5"), ("3D@0.7", "3d/moderate/iou0.7"), ("BEV@0.5", "bev/moderate/iou0.5"), ("BEV@0.7", "bev/moderate/iou0.7")]
    head = "| curtains | " + " | ".join(f"{c} R11" for c, _ in cols) + " | " + " | ".join(f"{c} R40" for c, _ in cols) + " |"
    sep = "|" + "---|" * (1 + 2 * len(cols))
    rows = []
    for k, res in enumerate(per_step):
        r11 = " | ".join(f"{res[f'{key}/R11']:.2f}" for _, key in cols)
        r40 = " | ".join(f"{res[f'{key}/R40']:.2f}" for _, key in cols)
        rows.append(f"| {k} | {r11} | {r40} |")
    return "\n".join(([f"**{title}**", ""] if title else []) + [head, sep, *rows])


def plot_sweep(per_step: list[dict[str, float]], path: Path, title: str = "") -> None:
    """AP (moderate, R11) versus number of curtains."""
    from lc_active.viz.bev import plt, save

    fig, ax = plt.subplots(figsize=(5, 3.5))
    ks = list(range(len(per_step)))
    for key, style in (("3d/moderate/iou0.5/R11", "o-"), ("3d/moderate/iou0.7/R11", "s-"), ("bev/moderate/iou0.5/R11", "o--"), ("bev/moderate/iou0.7/R11", "s--")):
        ax.plot(ks, [r[key] for r in per_step], style, label=key.replace("/moderate", "").replace("/R11", ""), ms=3)
    ax.set_xlabel("number of light curtains")
    ax.set_ylabel("AP (%), moderate, 11-point")
    ax.set_xticks(ks)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    ax.set_title(title, fontsize=9)
    save(fig, path)
