"""benchmarks/evidence_summary.py: parsing evidence.py printouts and the per-family means, by hand-worked numbers."""

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
from evidence_summary import read_groups, summary  # noqa: E402


def printout(aligned_missed_after: str) -> str:
    """The tail of an evidence.py printout (its layout, numbers made up)."""
    return f"""200 test frames, detector x.ckpt, 1 curtain(s) by oracle_errors
cars in range, curtains         cars  found beforefound after 1 curtain(s)  mean score before  after

reached, moderate                300         10.0%                  20.0%              0.075  0.118
reached, not moderate            345          3.5%                  18.0%              0.014  0.076

reached, moderate, by heading and single beam
aligned, beam seen                75         60.0%                  70.0%              0.283  0.352
aligned, beam missed             150          0.0%                  {aligned_missed_after}              0.003  0.063
oblique, beam seen                25         16.0%                   4.0%              0.077  0.026
oblique, beam missed              50          0.0%                   2.0%              0.000  0.006
"""


def test_read_groups_takes_each_row_by_its_exact_label():
    rows = read_groups(printout("30.0%"))
    assert rows["reached, moderate"] == (300, 10.0, 20.0)  # not "reached, not moderate"
    assert rows["aligned, beam missed"] == (150, 0.0, 30.0)
    assert rows["aligned, beam seen"] == (75, 60.0, 70.0)


def test_read_groups_rejects_a_printout_without_the_heading_split():
    with pytest.raises(ValueError, match="heading split"):
        read_groups(printout("30.0%").split("\nreached, moderate, by")[0])


def test_summary_means_over_seeds_and_sums_cars(tmp_path):
    for seed, share in ((0, "30.0%"), (1, "50.0%")):
        (tmp_path / f"fam_s{seed}_test.txt").write_text(printout(share))
    table = summary(str(tmp_path / "{family}_s{seed}_{world}.txt"), {"fam": [0, 1, 2], "other": [0]}, ["test", "unseen"])
    rows = [line for line in table.splitlines() if line.startswith("| fam (")]
    assert len(rows) == 1  # seed 2, the unseen world and the other family have no printout: skipped
    assert "fam (0,1)" in rows[0] and "| test |" in rows[0]
    # aligned, beam missed: mean 40.0, t(0.975, 1) = 12.706, s = 14.142, half = 12.706 * 14.142 / sqrt(2) = 127.06
    assert "| 40.0 [-87.1, 167.1] (300 cars) |" in rows[0]
    assert "| 10.0 [10.0, 10.0] → 20.0 [20.0, 20.0] (600 cars) |" in rows[0]  # reached, moderate: before → after
