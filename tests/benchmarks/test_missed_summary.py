"""benchmarks/missed_summary.py: families of curtain_diagnostics printouts on missed and seen cars, hand-worked."""

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "benchmarks"))
import missed_summary as M  # noqa: E402


def printout(reached: float, missed: tuple[float, float], seen: tuple[float, float]) -> str:
    """A curtain_diagnostics printout: the DP's reached share, and AP (R11, R40) after 1 and 3 curtains (0 and 2: 0)."""
    rows = [f"{'dp':<28}{name:>8}{100:>10}" + "".join(f"{a:>8.1f} /{b:>5.1f}" for a, b in ((0, 0), v, (0, 0), v))
            for name, v in (("seen", seen), ("missed", missed))]
    return "\n".join(["planner  returns/curtain  on GT cars  cars w/ LiDAR pt  ...",
                      f"{'dp':<28}{1000:>16}{'5.0%':>12}{'40.0%':>18}{'30.0%':>20}{f'{reached:.1f}%':>23}{'10/50':>14}",
                      "", f"{'planner':<28}{'cars':>8}{'moderate':>10}" + "".join(f"{f'k={k}':>14}" for k in range(4)), *rows])


def test_each_family_against_the_compared_one(tmp_path):
    files = {}
    for name, values in {"new": [(20.0, (2.0, 1.0), (50.0, 40.0)), (22.0, (4.0, 3.0), (54.0, 44.0))],
                         "old": [(18.0, (0.0, 0.0), (40.0, 30.0)), (19.0, (0.0, 0.0), (44.0, 34.0))]}.items():
        files[name] = []
        for seed, v in enumerate(values):
            path = tmp_path / f"{name}_s{seed}.txt"
            path.write_text(printout(*v))
            files[name].append(path)
    lines = M.summary({"old": files["old"], "new": files["new"]}, "new").splitlines()
    assert lines[1].startswith("old: 2 seeds, cars without a beam point that a curtain reaches: 18.5")
    assert lines[2].startswith("new: 2 seeds") and "21.0" in lines[2]
    assert len(lines) == 3 + 8  # one line per subset, curtain count and recall, against the one other family
    assert lines[3].startswith("AP on missed cars, R11, 3 curtains: new 3.0") and "old 0.0" in lines[3]
    assert "new - old 3.0" in lines[3]  # means 3.0 and 0.0
    assert lines[-1].startswith("AP on seen cars, R40, 1 curtain: new 42.0") and "new - old 10.0" in lines[-1]
