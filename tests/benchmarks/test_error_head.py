"""benchmarks/error_head.py: the ROC AUC against all pairs counted by brute force, and the top-share by hand."""

import math
import sys
from pathlib import Path

import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))
from error_head import roc_auc, top_share  # noqa: E402


def brute_force_auc(scores, labels):
    pos, neg = scores[labels], scores[~labels]
    wins = (pos[:, None] > neg[None, :]).double() + 0.5 * (pos[:, None] == neg[None, :]).double()
    return float(wins.mean())


def test_roc_auc_equals_the_pairwise_count_with_ties():
    g = torch.Generator().manual_seed(0)
    for n, levels in ((50, 5), (200, 1000), (31, 2)):
        scores = torch.randint(0, levels, (n,), generator=g).float() / levels  # many ties when levels is small
        labels = torch.rand(n, generator=g) < 0.3
        assert abs(roc_auc(scores, labels) - brute_force_auc(scores, labels)) < 1e-12


def test_roc_auc_extremes():
    labels = torch.tensor([False, False, True, True])
    assert roc_auc(torch.tensor([0.1, 0.2, 0.3, 0.4]), labels) == 1.0
    assert roc_auc(torch.tensor([0.4, 0.3, 0.2, 0.1]), labels) == 0.0
    assert roc_auc(torch.ones(4), labels) == 0.5
    assert math.isnan(roc_auc(torch.ones(4), torch.zeros(4, dtype=torch.bool)))


def test_top_share_counts_the_positives_among_the_highest_cells():
    scores = torch.tensor([0.9, 0.8, 0.1, 0.7, 0.2, 0.3, 0.05, 0.6, 0.4, 0.5])
    labels = torch.tensor([True, False, True, False, False, False, False, True, False, False])
    assert top_share(scores, labels, 0.2) == 1 / 3  # the two highest: 0.9 (positive) and 0.8
    assert top_share(scores, labels, 0.4) == 2 / 3  # adds 0.7 and 0.6 (positive)
