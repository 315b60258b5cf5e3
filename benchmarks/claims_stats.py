"""The paper-claims study (``benchmarks/reproduce.py``), part 3: statistics over seeds: mean ± std and the
2 × std rule for a real difference (the v2 study), and 95 % Student-t intervals of a mean, of a paired difference
(the same seeds' models, e.g. one curtain against none) and of an unpaired difference (Welch), which call a
difference real when its interval excludes zero (the v3 study)."""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path


# ----------------------------------------------------------------------------------------------- statistics
def read_sweep(path: Path) -> list[dict[str, float]]:
    with open(path) as f:
        return [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f)]


def seed_family(runs: Path, name: str, prefixes: tuple[str, ...] = (), seeds=range(5)) -> list[tuple]:
    """The seeds of one run family that are done: ``(seed, sweep of <name>[_s<seed>], sweep of <prefix>_<name>[_s<seed>]
    for each prefix)`` (test sweeps, :func:`read_sweep`), for each seed whose run and every prefixed evaluation under
    ``runs`` have a ``sweep_test.csv``; seed 0's run is ``name`` itself."""
    out = []
    for s in seeds:
        run = name + (f"_s{s}" if s else "")
        paths = [runs / run / "sweep_test.csv"] + [runs / f"{prefix}_{run}" / "sweep_test.csv" for prefix in prefixes]
        if all(p.is_file() for p in paths):
            out.append((s, *[read_sweep(p) for p in paths]))
    return out


def seed_values(pattern: str, seeds, curtains: int, metric: str) -> list[float]:
    """One metric (e.g. ``"3d/moderate/iou0.5/R11"``) after ``curtains`` curtains, from the test sweep
    (``sweep_test.csv``) of each seed's run folder: ``pattern`` with ``{seed}`` filled in, in the order of ``seeds``."""
    return [read_sweep(Path(pattern.format(seed=s)) / "sweep_test.csv")[curtains][metric] for s in seeds]


def world_rows(test: list[list[dict[str, float]]], unseen: list[list[dict[str, float]]], key: str) -> dict[str, list[float]]:
    """Per-seed values of one metric ``key`` for models tested on two worlds: ``test`` and ``unseen`` hold each seed's
    sweep (:func:`read_sweep`) on the held-out and on the unseen world, in the same seed order. Rows: AP after 0 / 1 /
    3 curtains on each world, the retention (unseen / test at 0 curtains, %) and the gain of one curtain on each."""
    rows = {f"test k={k}": [t[k][key] for t in test] for k in (0, 1, 3)}
    rows.update({f"unseen k={k}": [u[k][key] for u in unseen] for k in (0, 1, 3)})
    rows["retention at 0 (%)"] = [100 * u[0][key] / t[0][key] for t, u in zip(test, unseen)]
    rows["test: one curtain adds"] = [t[1][key] - t[0][key] for t in test]
    rows["unseen: one curtain adds"] = [u[1][key] - u[0][key] for u in unseen]
    return rows


def mean_std(values: list[float]) -> tuple[float, float | None]:
    """Mean and sample standard deviation (``None`` for a single value: unknown)."""
    m = sum(values) / len(values)
    return m, (math.sqrt(sum((v - m) ** 2 for v in values) / (len(values) - 1)) if len(values) > 1 else None)


def fmt_std(values: list[float]) -> str:
    """``62.5 ± 1.2`` over seeds, ``62.5`` for one seed, ``–`` for none."""
    if not values:
        return "–"
    m, s = mean_std(values)
    return f"{m:.1f}" if s is None else f"{m:.1f} ± {s:.1f}"


class Judged:
    """A difference ``delta`` with a verdict ``real`` (each rule's class defines both): a gain or a loss is real.
    ``upper`` is the most the difference can be by the rule, ``upper_what`` says what it is (for a bar: ``upper < bar``)."""

    delta: float
    real: bool
    upper: float
    upper_what: str

    @property
    def gain(self) -> bool:
        return self.real and self.delta > 0

    @property
    def loss(self) -> bool:
        return self.real and self.delta < 0


@dataclass(frozen=True)
class Diff(Judged):
    """``mean(a) - mean(b)`` and the larger of the two stds over seeds (``None`` if neither has two seeds)."""

    delta: float
    spread: float | None
    provisional: bool  # a side has a single seed: its std, and so the larger std, is unknown

    @property
    def real(self) -> bool:
        """Exceeds twice the larger std (with no spread known: any difference, provisionally)."""
        return abs(self.delta) > 2 * self.spread if self.spread is not None else self.delta != 0

    #: what :attr:`upper` is, for a report: the v2 rule judges a bar (``upper < bar``) on the mean
    upper_what = "the mean"

    @property
    def upper(self) -> float:
        return self.delta

    def __str__(self) -> str:
        if self.spread is None:
            return f"{self.delta:+.1f} (one seed each: spread unknown, provisional)"
        bound = "≥ " if self.provisional else "= "
        margin = abs(self.delta) - 2 * self.spread
        verdict = ("no difference" if self.delta == 0 == self.spread else f"real by {margin:.1f}" if self.real
                   else f"not real, {-margin + 0.0:.1f} short")  # + 0.0: no "-0.0"
        note = "; one side has one seed: provisional" if self.provisional else ""
        return f"{self.delta:+.1f} (2 × larger std {bound}{2 * self.spread:.1f}: {verdict}{note})"


def diff_std(a: list[float], b: list[float]) -> Diff:
    stds = [s for s in (mean_std(a)[1], mean_std(b)[1]) if s is not None]
    return Diff(mean_std(a)[0] - mean_std(b)[0], max(stds) if stds else None, min(len(a), len(b)) < 2)


def oracle_fraction(dp_gain: float, oracle_gain: float) -> float | None:
    """The share of the oracle's gain that the DP's gain recovers; ``None`` if the oracle gains nothing."""
    return dp_gain / oracle_gain if oracle_gain > 0 else None




# ----------------------------------------------------------------------------------------------- t intervals
def _incomplete_beta(a: float, b: float, x: float) -> float:
    """Regularised incomplete beta I_x(a, b) for 0 <= x <= 1: its continued fraction, evaluated two terms per
    step by the modified Lentz method, on the side of the mean where it converges fast."""
    if x <= 0.0 or x >= 1.0:
        return max(0.0, min(1.0, x))
    if x > (a + 1) / (a + b + 2):
        return 1.0 - _incomplete_beta(b, a, 1.0 - x)
    guard = lambda v: v if abs(v) > 1e-300 else 1e-300  # noqa: E731
    c, d = 1.0, 1.0 / guard(1.0 - (a + b) * x / (a + 1))
    fraction = d
    for m in range(1, 400):
        even = m * (b - m) * x / ((a + 2 * m - 1) * (a + 2 * m))
        odd = -(a + m) * (a + b + m) * x / ((a + 2 * m) * (a + 2 * m + 1))
        for term in (even, odd):
            d = 1.0 / guard(1.0 + term * d)
            c = guard(1.0 + term / c)
            fraction *= c * d
        if abs(c * d - 1.0) < 1e-15:
            break
    front = math.exp(math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b) + a * math.log(x) + b * math.log1p(-x))
    return front * fraction / a


def t_cdf(t: float, df: float) -> float:
    """Student-t cumulative distribution with ``df`` degrees of freedom."""
    tail = 0.5 * _incomplete_beta(df / 2, 0.5, df / (df + t * t))
    return 1.0 - tail if t >= 0 else tail


def t_quantile(p: float, df: float) -> float:
    """The Student-t quantile: t with ``t_cdf(t, df) = p`` (bisection to 1e-10)."""
    if not 0.0 < p < 1.0 or df <= 0:
        raise ValueError(f"t_quantile needs 0 < p < 1 and df > 0, got p={p}, df={df}")
    if p < 0.5:
        return -t_quantile(1.0 - p, df)
    lo, hi = 0.0, 1.0
    while t_cdf(hi, df) < p:
        lo, hi = hi, 2 * hi
    while hi - lo > 1e-10 * max(1.0, hi):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if t_cdf(mid, df) < p else (lo, mid)
    return (lo + hi) / 2


@dataclass(frozen=True)
class Interval:
    """A mean (or a difference of means) with its two-sided ``level`` Student-t interval over ``n`` seeds
    (``low``/``high`` are ``None`` with fewer than two seeds on a side: the spread is unknown)."""

    mean: float
    low: float | None
    high: float | None
    n: int
    level: float = 0.95

    @property
    def known(self) -> bool:
        return self.low is not None

    @property
    def real(self) -> bool:
        """The interval excludes zero (for a difference: the two sides differ)."""
        return self.known and (self.low > 0 or self.high < 0)

    @property
    def gain(self) -> bool:
        return self.real and self.mean > 0

    def __str__(self) -> str:
        if not self.known:
            return f"{self.mean:.1f} (n={self.n}: interval unknown)"
        return f"{self.mean:.1f} [{self.low:.1f}, {self.high:.1f}]"


def t_interval(values: list[float], level: float = 0.95) -> Interval:
    """Mean of ``values`` (one per seed) with its Student-t interval."""
    m, s = mean_std(values)
    if s is None:
        return Interval(m, None, None, len(values), level)
    half = t_quantile(0.5 + level / 2, len(values) - 1) * s / math.sqrt(len(values))
    return Interval(m, m - half, m + half, len(values), level)


def paired(a: list[float], b: list[float], level: float = 0.95) -> Interval:
    """``a - b`` seed by seed (the same seeds' models measured two ways, e.g. after one curtain and none)."""
    if len(a) != len(b):
        raise ValueError(f"a paired difference needs one value per seed on both sides, got {len(a)} and {len(b)}")
    return t_interval([x - y for x, y in zip(a, b)], level)


def welch(a: list[float], b: list[float], level: float = 0.95) -> Interval:
    """``mean(a) - mean(b)`` of independent models with Welch's interval (unequal variances; Welch-Satterthwaite
    degrees of freedom)."""
    (ma, sa), (mb, sb) = mean_std(a), mean_std(b)
    n = min(len(a), len(b))
    if sa is None or sb is None:
        return Interval(ma - mb, None, None, n, level)
    va, vb = sa * sa / len(a), sb * sb / len(b)
    if va + vb == 0:
        return Interval(ma - mb, ma - mb, ma - mb, n, level)
    df = (va + vb) ** 2 / (va * va / (len(a) - 1) + vb * vb / (len(b) - 1))
    half = t_quantile(0.5 + level / 2, df) * math.sqrt(va + vb)
    return Interval(ma - mb, ma - mb - half, ma - mb + half, n, level)


@dataclass(frozen=True)
class IntervalDiff(Judged):
    """A difference judged by its 95 % interval (the v3 rule), with :class:`Diff`'s interface."""

    interval: Interval
    paired: bool

    @property
    def delta(self) -> float:
        return self.interval.mean

    @property
    def provisional(self) -> bool:
        return not self.interval.known

    @property
    def real(self) -> bool:
        return self.interval.real if self.interval.known else self.delta != 0

    @property
    def upper(self) -> float:
        """The most the difference can be: its interval's upper bound (the mean while the interval is unknown); a
        bar ``upper < bar`` then holds over the whole interval."""
        return self.interval.high if self.interval.known else self.delta

    @property
    def upper_what(self) -> str:
        return "the 95 % interval" if self.interval.known else "the mean"

    def __str__(self) -> str:
        i = self.interval
        if not i.known:
            return f"{i.mean:+.1f} (one seed on a side: interval unknown, provisional)"
        how = "paired over seeds" if self.paired else "Welch"
        return f"{i.mean:+.1f} (95 % interval [{i.low:+.1f}, {i.high:+.1f}], {how}: {'real' if i.real else 'not real'})"


# ----------------------------------------------------------------------------------------------- the study's rule
RULES = ("std2", "t95")  # v2: twice the larger std; v3: the 95 % interval of the difference excludes zero
_rule = "std2"


def use_rule(rule: str) -> None:
    """Judge and format every later :func:`diff` / :func:`fmt` by ``rule`` (one of ``RULES``)."""
    global _rule
    if rule not in RULES:
        raise ValueError(f"unknown rule {rule!r}; one of {RULES}")
    _rule = rule


def rule() -> str:
    return _rule


def fmt(values: list[float]) -> str:
    """Over seeds: ``62.5 ± 1.2`` (std2) or ``62.5 [60.1, 64.9]`` (t95, the 95 % interval of the mean); one seed:
    ``62.5``; none: ``–``."""
    if _rule == "std2" or len(values) < 2:
        return fmt_std(values)
    return str(t_interval(values))


def diff(a: list[float], b: list[float], paired_seeds: bool = False) -> Diff | IntervalDiff:
    """``mean(a) - mean(b)`` judged by the study's rule; with t95 and ``paired_seeds`` (the same seeds' models, in
    the same order, measured two ways) the paired interval, else Welch's."""
    if _rule == "std2":
        return diff_std(a, b)
    if paired_seeds and len(a) == len(b):
        return IntervalDiff(paired(a, b), True)
    return IntervalDiff(welch(a, b), False)
