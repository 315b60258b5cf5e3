"""benchmarks/heading_probe.py: heading classes, the probe and its recall table against hand-worked cases."""

import math
import sys
from pathlib import Path

import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))
from heading_probe import fit_probe, nearest_heading, recall_table, two_fold  # noqa: E402


def test_nearest_heading_is_modulo_half_turns():
    two = torch.tensor([0.0, math.pi / 2])
    yaw = torch.tensor([math.radians(d) for d in (10.0, 50.0, 170.0, -100.0, 200.0, -44.0)])
    assert nearest_heading(yaw, two).tolist() == [0, 1, 0, 1, 0, 0]
    four = torch.tensor([0.0, math.pi / 4, math.pi / 2, 3 * math.pi / 4])
    yaw = torch.tensor([math.radians(d) for d in (20.0, 30.0, 100.0, 150.0, -30.0, 179.0)])
    assert nearest_heading(yaw, four).tolist() == [0, 1, 2, 3, 3, 0]


def _blobs(n0: int, n1: int, gap: float, seed: int = 0):
    g = torch.Generator().manual_seed(seed)
    x = torch.randn(n0 + n1, 8, generator=g)
    label = torch.cat((torch.zeros(n0, dtype=torch.long), torch.ones(n1, dtype=torch.long)))
    x[:, 0] += gap * label  # the classes differ along one feature only
    return x, label


def test_probe_separates_separable_classes_and_balances_a_rare_one():
    x, label = _blobs(400, 40, gap=8.0)
    assert (fit_probe(x, label, 2)(x) == label).all()
    # overlapping classes, one ten times rarer: a balanced probe recalls the rare class about as well as the common
    x, label = _blobs(2000, 200, gap=2.0)
    pred = fit_probe(x, label, 2)(x)
    recall = [(pred[label == c] == c).float().mean().item() for c in (0, 1)]
    assert abs(recall[0] - recall[1]) < 0.1 and min(recall) > 0.75  # Bayes-balanced recall here: Phi(1) = 0.84
    plain = fit_probe(x, label, 2, balanced=False)(x)  # unweighted: the accuracy, bought with the rare class's recall
    assert (plain == label).float().mean() > (pred == label).float().mean()
    assert (plain[label == 1] == 1).float().mean() < recall[1] - 0.2


def test_two_fold_predicts_each_car_from_the_other_half():
    x, label = _blobs(100, 100, gap=8.0)
    assert (two_fold(x, label, 2) == label).all()
    x = torch.randn(200, 8, generator=torch.Generator().manual_seed(1))  # no signal: near chance out of sample
    label = torch.arange(200) // 100
    assert abs((two_fold(x, label, 2) == label).float().mean().item() - 0.5) < 0.15


def test_recall_table_by_hand():
    label = torch.tensor([0, 0, 0, 1, 1])
    lines = recall_table("w", label, {"head": torch.tensor([0, 0, 0, 0, 1]), "probe": torch.tensor([0, 1, 0, 1, 1])}, [0, 90])
    rows = [line.split() for line in lines]
    assert rows[0] == ["w", "0", "deg", "3", "100.0", "66.7"]
    assert rows[1] == ["w", "90", "deg", "2", "50.0", "100.0"]
    assert rows[2] == ["w", "all", "5", "80.0", "80.0"]
