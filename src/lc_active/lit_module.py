"""LightningModule: the detector, its losses and its optimiser.

Training batches arrive from ``ActiveDataModule.on_after_batch_transfer`` already holding the fused point
cloud of each sample (single-beam LiDAR + its k curtains, generated with this module's current weights),
so ``training_step`` is plain supervised learning in train mode. Evaluation (the curtain sweep, noise,
timing, figures) is done by callbacks in ``lc_active.callbacks``.
"""

from __future__ import annotations

import lightning as L
import torch

from lc_active.error_map import error_boxes, error_loss, error_target_map
from lc_active.models.second.model import one_cpu_thread
from lc_active.models.second.optim import build_optimizer

__all__ = ["ActiveDetectorModule", "training_targets"]


def training_targets(boxes: list[torch.Tensor], names: list[list[str]], classes: tuple[str, ...]) -> list[torch.Tensor]:
    """GT boxes of the trained classes per sample (the paper drops every other class, DontCare included)."""
    out = []
    for b, n in zip(boxes, names):
        keep = torch.tensor([name in classes for name in n], dtype=torch.bool, device=b.device)
        out.append(b[keep] if len(n) else b.reshape(0, 7))
    return out


class ActiveDetectorModule(L.LightningModule):
    """Wraps a ``SECOND`` detector.

    Args:
        detector: the detector (``forward(points, batch_size)``, ``loss``, ``predict``, ``optim_hparams``).
        classes: trained classes (paper: Car only).
        total_steps: length of the one-cycle schedule; ``None`` = the trainer's estimated stepping batches.
        neutral_classes: GT classes whose detections are neither true nor false positives in the error head's target
            (KITTI: ``Van`` for ``Car``; only read when the detector has an error head, ``lc_active.error_map``).
    """

    def __init__(self, detector: torch.nn.Module, classes: tuple[str, ...] = ("Car",), total_steps: int | None = None,
                 neutral_classes: tuple[str, ...] = ("Van",)) -> None:
        super().__init__()
        self.detector = detector
        self.classes = tuple(classes)
        self.neutral_classes = tuple(neutral_classes)
        self.total_steps = total_steps
        self.batchnorm_frozen = False  # set by PopulationBatchNorm(statistics="frozen"); kept in checkpoints
        self.save_hyperparameters(ignore=["detector"])

    def forward(self, points: torch.Tensor, batch_size: int) -> dict[str, torch.Tensor]:
        return self.detector(points, batch_size)

    def training_step(self, batch, batch_idx: int) -> torch.Tensor:
        scenes = batch.scenes
        if self.batchnorm_frozen:  # normalise with the frozen statistics, as curtain planning and evaluation do
            for m in self.detector.modules():
                if isinstance(m, torch.nn.modules.batchnorm._BatchNorm):
                    m.eval()
        outputs = self.detector(batch.points, len(scenes))
        gts = training_targets(scenes.boxes, scenes.names, self.classes)
        losses = self.detector.loss(outputs, gts, batch.points)
        bs = len(scenes)
        if "error_logits" in outputs:  # the error head learns where these very detections are wrong
            losses["error"] = self.error_head_loss(outputs, gts, training_targets(scenes.boxes, scenes.names, self.neutral_classes))
            losses["loss"] = losses["loss"] + losses["error"]
            self.log("train/error", losses["error"].detach(), batch_size=bs)
        self.log("train/loss", losses["loss"], prog_bar=True, batch_size=bs)
        for key in ("cls", "loc", "dir", "heading"):  # "heading": class_head="heading" only
            if key in losses:
                self.log(f"train/{key}", losses[key], batch_size=bs)
        self.log("train/curtains", batch.num_curtains.float().mean(), batch_size=bs)
        self.log("train/points", batch.points.new_tensor(batch.points.shape[0] / bs), batch_size=bs)
        return losses["loss"]

    def error_head_loss(self, outputs: dict, gts: list[torch.Tensor], neutral: list[torch.Tensor]) -> torch.Tensor:
        """The error head's loss (``lc_active.error_map``): its target is the footprints of the errors of the
        detections decoded from ``outputs`` (the error oracle's rule, at the model's score threshold)."""
        detections = self.detector.predict(outputs)
        boxes = error_boxes(detections, gts, neutral, score_threshold=self.detector.post_cfg["score_threshold"])
        return error_loss(outputs["error_logits"], error_target_map(boxes, self.detector.anchors))

    def on_save_checkpoint(self, checkpoint: dict) -> None:
        checkpoint["batchnorm_frozen"] = self.batchnorm_frozen

    def on_load_checkpoint(self, checkpoint: dict) -> None:
        self.batchnorm_frozen = bool(checkpoint.get("batchnorm_frozen", False))

    def backward(self, loss: torch.Tensor, *args, **kwargs) -> None:
        """Backward on one CPU thread, like the detector's forward: spconv's CPU backward scatters gradients
        in a thread-dependent order, so this keeps training bit-reproducible at any thread count."""
        with one_cpu_thread(loss.device.type == "cpu"):
            super().backward(loss, *args, **kwargs)

    def validation_step(self, batch, batch_idx: int) -> None:
        """Validation loss on the single-beam cloud; AP sweeps are computed by the curtain-sweep callback."""
        scenes = batch.scenes
        outputs = self.detector(batch.points, len(scenes))
        losses = self.detector.loss(outputs, training_targets(scenes.boxes, scenes.names, self.classes), batch.points)
        self.log("val/loss", losses["loss"], prog_bar=True, batch_size=len(scenes), sync_dist=True)

    def test_step(self, batch, batch_idx: int) -> None:
        """Nothing to compute per batch: the callbacks run the loop on test batches."""

    def configure_optimizers(self):
        total = self.total_steps or int(self.trainer.estimated_stepping_batches)
        hparams = dict(getattr(self.detector, "optim_hparams", {}))
        optimizer, scheduler = build_optimizer(self.parameters(), total_steps=max(total, 1), **hparams)
        return {"optimizer": optimizer, "lr_scheduler": {"scheduler": scheduler, "interval": "step"}}
