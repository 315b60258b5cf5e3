"""A schedule of the training curtains' ground-truth share: from the oracle's curtains to the DP's.

Why (issue 23, ``results/findability.md``): a detector trained with curtains placed from ground truth learns what a
car seen only by a curtain looks like, but at test time its curtains come from the DP on its own uncertainty. Mixing
the two at a constant share (``planner.oracle_fraction=0.5``) gives the detector both kinds all along. This schedule
gives it the ground-truth curtains first, while it learns what returns on cars are, and hands over to the DP's by the
end, so the last steps train on the curtains it will be tested with.

With ``oracle_final_fraction`` set, the share of a training step's samples whose curtain is placed from ground truth
falls linearly from the planner's ``oracle_fraction`` at the first step to ``oracle_final_fraction`` at the last
(``trainer.max_steps``)::

    fraction(step) = start + (final - start) * step / (max_steps - 1)

With ``planner.oracle_fraction=1`` and a final fraction of 0, the mean share over training is 0.5, as in the
constant mixture: the same number of ground-truth curtains, in another order. After fit the planner keeps the final
fraction, and a test run (after fit, or ``lc_active.evaluate`` of the checkpoint with the same settings) starts from
it: the test sweep of a schedule to 0 is the DP's.
"""

from __future__ import annotations

import warnings

import lightning as L

__all__ = ["OracleFractionSchedule"]


class OracleFractionSchedule(L.Callback):
    """Set the training planner's ``oracle_fraction`` before every training step (see module docstring).

    Args:
        final_fraction: the share at the last step, in [0, 1]; ``None`` disables the schedule (the planner keeps its
            configured share).

    The planner is the one the training curtains come from, ``trainer.datamodule.loop.planner``; it must have an
    ``oracle_fraction`` (``planner=oracle`` or ``planner=oracle_errors``).
    """

    def __init__(self, final_fraction: float | None = None) -> None:
        if final_fraction is not None and not 0.0 <= float(final_fraction) <= 1.0:
            raise ValueError(f"oracle_final_fraction must be in [0, 1] or null, got {final_fraction}")
        self.final_fraction = None if final_fraction is None else float(final_fraction)
        self.start_fraction: float | None = None

    @staticmethod
    def _planner(trainer: L.Trainer):
        planner = trainer.datamodule.loop.planner
        if not hasattr(planner, "oracle_fraction"):
            raise ValueError(
                f"oracle_final_fraction schedules the share of ground-truth training curtains, but the training planner "
                f"{type(planner).__name__} places none: use planner=oracle (or oracle_errors), or set oracle_final_fraction=null"
            )
        return planner

    def fraction(self, step: int, max_steps: int) -> float:
        """The ground-truth share of training step ``step`` (0-based) of ``max_steps``."""
        progress = min(max(step, 0) / max(max_steps - 1, 1), 1.0)
        return self.start_fraction + (self.final_fraction - self.start_fraction) * progress

    def _set(self, trainer: L.Trainer) -> None:
        if trainer.max_steps is None or trainer.max_steps < 1:
            raise ValueError("oracle_final_fraction needs a finite trainer.max_steps (the schedule's length)")
        self._planner(trainer).oracle_fraction = self.fraction(trainer.global_step, trainer.max_steps)

    def on_train_start(self, trainer: L.Trainer, pl_module: L.LightningModule) -> None:
        if self.final_fraction is None:
            return
        planner = self._planner(trainer)
        if self.start_fraction is None:
            self.start_fraction = float(planner.oracle_fraction)
        self._set(trainer)  # the first step's batch (or a resumed run's next one)

    def on_train_batch_end(self, trainer: L.Trainer, pl_module: L.LightningModule, outputs, batch, batch_idx: int) -> None:
        # Lightning moves a batch to the device (where its curtains are made) before on_train_batch_start, so the
        # next step's share is set here, after the optimiser step has advanced global_step
        if self.final_fraction is not None:
            self._set(trainer)

    def on_test_start(self, trainer: L.Trainer, pl_module: L.LightningModule) -> None:
        # the curtains the trained detector was handed over to, also when a checkpoint is evaluated without a fit
        if self.final_fraction is None:
            return
        planner = self._planner(trainer)
        if planner.oracle_fraction != self.final_fraction:  # an evaluation without the fit: say whose curtains these are
            fallback = getattr(planner, "fallback", None)
            fallback = "the DP on the loop's map" if fallback is None else type(fallback).__name__
            warnings.warn(
                f"oracle_final_fraction={self.final_fraction}: the test curtains are placed from ground truth for that share "
                f"of the samples (where the schedule ended), not for the planner's configured {planner.oracle_fraction}; the "
                f"others come from {fallback}. To test the oracle itself, set oracle_final_fraction=null",
                stacklevel=2)
        planner.oracle_fraction = self.final_fraction
