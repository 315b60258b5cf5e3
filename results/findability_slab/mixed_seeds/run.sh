#!/usr/bin/env bash
# The missed cars over seeds: for each seed with a checkpoint, three DP curtains with curtain memory on the GT-mixed
# model (results/streets/runs/mixfrozen_vkitti[_s<seed>]) and on the claims study's main model
# (results/claims_v3/runs/dp3_s<seed>), 200 test frames (benchmarks/curtain_diagnostics.py, evaluation only);
# then the summary over the seeds done (summary.txt). Re-run to add seeds.
cd "$(dirname "$0")/../../.." && export OMP_NUM_THREADS=1 WANDB_MODE=disabled
here=results/findability_slab/mixed_seeds
for s in 0 1 2 3 4; do
  mixed=results/streets/runs/mixfrozen_vkitti$([ $s = 0 ] || echo _s$s)/checkpoints/last.ckpt
  for pair in "mixed:$mixed" "dp3:results/claims_v3/runs/dp3_s$s/checkpoints/last.ckpt"; do
    name=${pair%%:*}; ckpt=${pair#*:}; out=$here/${name}_s$s.txt
    # a training still running already has a last.ckpt (of its first epoch): wait for its test sweep
    [ -s $out ] || [ ! -f $(dirname $(dirname $ckpt))/sweep_test.csv ] || { python benchmarks/curtain_diagnostics.py --ckpt $ckpt --frames 200 --curtains 3 \
      curtain_memory=true --planners dp > $out.part 2> $out.log && mv $out.part $out; }
  done
done
python - > $here/summary.txt <<'PY'
import sys
from pathlib import Path
sys.path.insert(0, "benchmarks")
from claims_stats import t_interval, welch
from curtain_diagnostics import read_report
here = Path("results/findability_slab/mixed_seeds")
ap, reach = {}, {}  # (model, subset) -> per seed [(R11, R40) at k = 0..3]; model -> per seed share reached
for f in sorted(here.glob("*_s[0-9].txt")):
    model = f.stem.rsplit("_", 1)[0]
    reached, aps = read_report(f.read_text())
    reach.setdefault(model, []).append(reached["dp"])
    for (_, subset), (_, per_k) in aps.items():
        ap.setdefault((model, subset), []).append(per_k)
print("three DP curtains with curtain memory, 200 test frames; mean [95 % t-interval] over seeds; a - b: Welch")
for model, shares in reach.items():
    print(f"{model}: {len(shares)} seeds, cars without a beam point that a curtain reaches: {t_interval(shares)} %")
for subset in ("missed", "seen"):
    for k, r, what in ((3, 0, "R11, 3 curtains"), (3, 1, "R40, 3 curtains"), (1, 0, "R11, 1 curtain"), (1, 1, "R40, 1 curtain")):
        a, b = ([per_k[k][r] for per_k in ap.get((m, subset), [])] for m in ("mixed", "dp3"))
        if a and b:
            print(f"AP on {subset} cars, {what}: mixed {t_interval(a)}, dp3 {t_interval(b)}, mixed - dp3 {welch(a, b) if min(len(a), len(b)) > 1 else 'n/a'}")
PY
cat $here/summary.txt
