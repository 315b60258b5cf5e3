#!/usr/bin/env bash
# The missed cars over seeds for the ground-truth-to-DP schedule: for each seed with a finished training, three DP
# curtains with curtain memory on results/streets/runs/schedule_vkitti[_s<seed>], 200 test frames
# (benchmarks/curtain_diagnostics.py, evaluation only), as ../mixed_seeds/run.sh does for the constant mixture and the
# main model (whose reports it reads); then the summary over the seeds done (summary.txt). Re-run to add seeds.
cd "$(dirname "$0")/../../.." && export OMP_NUM_THREADS=1 WANDB_MODE=disabled
here=results/findability_slab/schedule_seeds
for s in 0 1 2 3 4; do
  run=results/streets/runs/schedule_vkitti$([ $s = 0 ] || echo _s$s); out=$here/schedule_s$s.txt
  # a training still running already has a last.ckpt (of its first epoch): wait for its test sweep
  [ -s $out ] || [ ! -f $run/sweep_test.csv ] || { python benchmarks/curtain_diagnostics.py --ckpt $run/checkpoints/last.ckpt \
    --frames 200 --curtains 3 curtain_memory=true --planners dp > $out.part 2> $out.log && mv $out.part $out; }
done
python - > $here/summary.txt <<'PY'
import sys
from pathlib import Path
sys.path.insert(0, "benchmarks")
from claims_stats import t_interval, welch
from curtain_diagnostics import read_report
folders = {"schedule": Path("results/findability_slab/schedule_seeds"), "mixed": Path("results/findability_slab/mixed_seeds"),
           "dp3": Path("results/findability_slab/mixed_seeds")}
ap, reach = {}, {}  # (model, subset) -> per seed [(R11, R40) at k = 0..3]; model -> per seed share reached
for model, here in folders.items():
    for f in sorted(here.glob(f"{model}_s[0-9].txt")):
        reached, aps = read_report(f.read_text())
        reach.setdefault(model, []).append(reached["dp"])
        for (_, subset), (_, per_k) in aps.items():
            ap.setdefault((model, subset), []).append(per_k)
print("three DP curtains with curtain memory, 200 test frames; mean [95 % t-interval] over seeds; a - b: Welch")
for model, shares in reach.items():
    print(f"{model}: {len(shares)} seeds, cars without a beam point that a curtain reaches: {t_interval(shares)} %")
for subset in ("missed", "seen"):
    for k, r, what in ((3, 0, "R11, 3 curtains"), (3, 1, "R40, 3 curtains"), (1, 0, "R11, 1 curtain"), (1, 1, "R40, 1 curtain")):
        a = [per_k[k][r] for per_k in ap.get(("schedule", subset), [])]
        for other in ("mixed", "dp3"):
            b = [per_k[k][r] for per_k in ap.get((other, subset), [])]
            if a and b:
                print(f"AP on {subset} cars, {what}: schedule {t_interval(a)}, {other} {t_interval(b)}, "
                      f"schedule - {other} {welch(a, b) if min(len(a), len(b)) > 1 else 'n/a'}")
PY
cat $here/summary.txt
