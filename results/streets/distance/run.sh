#!/usr/bin/env bash
# Issue 21: is the unseen world's AP drop distance or generalisation? The claims study's five main models
# (results/claims_v3/runs/dp3_s<seed>), one DP curtain, AP on the cars nearer than 30 m and beyond, on the
# held-out test world and on the unseen world (evaluation only; ~1.5 min each beside two trainings).
cd "$(dirname "$0")/../../.." && export OMP_NUM_THREADS=1 WANDB_MODE=disabled
for s in 0 1 2 3 4; do
  for world in test unseen; do
    out=results/streets/distance/dp3_s${s}_$world.txt
    [ -s $out ] && continue
    python benchmarks/curtain_diagnostics.py --ckpt results/claims_v3/runs/dp3_s$s/checkpoints/last.ckpt --frames 200 \
      --curtains 1 "data.test_dataset.worlds=[$world]" --planners dp > $out.part 2> $out.log && mv $out.part $out
  done
done
# the summary: mean and 95 % t-interval over the five seeds of each subset's AP, and the unseen / test ratio
python - > results/streets/distance/summary.txt <<'PY'
import sys
sys.path.insert(0, "benchmarks")
from claims_stats import t_interval
from curtain_diagnostics import read_report
rows = {}  # (world, subset) -> per seed [moderate cars, R11 and R40 at k=0, R11 and R40 at k=1]
for s in range(5):
    for world in ("test", "unseen"):
        _, aps = read_report(open(f"results/streets/distance/dp3_s{s}_{world}.txt").read())
        for (_, subset), (moderate, per_k) in aps.items():
            rows.setdefault((world, subset), []).append([moderate, *per_k[0], *per_k[1]])
print("3D AP@0.5 moderate, the claims study's five main models (dp3_s0..4), mean [95 % t-interval] over seeds")
print(f"{'subset':<8}{'moderate cars':>14}{'test, k=0 R11':>20}{'unseen, k=0 R11':>20}{'unseen/test':>13}"
      f"{'test, k=0 R40':>20}{'unseen, k=0 R40':>20}{'test +1 curtain R11':>22}{'unseen +1 R11':>18}")
for subset in ("seen", "missed", "near", "far"):
    t, u = rows[("test", subset)], rows[("unseen", subset)]
    ratio = [b[1] / a[1] if a[1] else float("nan") for a, b in zip(t, u)]
    print(f"{subset:<8}{f'{t[0][0]:.0f} / {u[0][0]:.0f}':>14}{str(t_interval([r[1] for r in t])):>20}{str(t_interval([r[1] for r in u])):>20}"
          f"{sum(ratio) / len(ratio):>12.0%} {str(t_interval([r[2] for r in t])):>20}{str(t_interval([r[2] for r in u])):>20}"
          f"{str(t_interval([r[3] - r[1] for r in t])):>22}{str(t_interval([r[3] - r[1] for r in u])):>18}")
PY
