"""benchmarks/bn_population.py: BatchNorm statistics re-estimated over a set of batches, against numpy by hand."""

import sys
from pathlib import Path

import numpy as np
import pytest
import torch

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "benchmarks"))
import bn_population as B  # noqa: E402


class PointNorm(torch.nn.Module):
    """A detector-shaped module (``forward(points, batch_size)``): one BatchNorm over the points' 4 features."""

    def __init__(self) -> None:
        super().__init__()
        self.norm = torch.nn.BatchNorm1d(4, momentum=0.01)

    def forward(self, points: torch.Tensor, batch_size: int) -> torch.Tensor:
        return self.norm(points[:, 1:])


def test_running_statistics_become_the_average_of_the_batch_statistics():
    gen = torch.Generator().manual_seed(0)
    # three batches of 50 points from different distributions (as clouds with 0 or 3 curtains differ)
    batches = [torch.cat((torch.zeros(50, 1), torch.randn(50, 4, generator=gen) * scale + shift), 1)
               for scale, shift in ((1.0, 0.0), (3.0, 2.0), (0.5, -1.0))]
    model = PointNorm()
    model.norm.running_mean.fill_(7.0)  # stale statistics that must be forgotten
    B.population_statistics(model, [(b, 1) for b in batches])
    feats = [b[:, 1:].numpy().astype(np.float64) for b in batches]
    np.testing.assert_allclose(model.norm.running_mean.numpy(), np.mean([f.mean(0) for f in feats], 0), rtol=1e-5)
    np.testing.assert_allclose(model.norm.running_var.numpy(), np.mean([f.var(0, ddof=1) for f in feats], 0), rtol=1e-5)
    assert not model.training and model.norm.momentum == 0.01  # eval mode, its momentum restored
    out = model(batches[1], 1)  # eval: normalised with the new statistics
    expected = (feats[1] - model.norm.running_mean.numpy()) / np.sqrt(model.norm.running_var.numpy() + model.norm.eps)
    np.testing.assert_allclose(out.detach().numpy(), expected, rtol=1e-4, atol=1e-5)


def test_a_detector_without_batchnorm_is_refused():
    with pytest.raises(ValueError, match="no BatchNorm"):
        B.population_statistics(torch.nn.Linear(4, 4), [])
