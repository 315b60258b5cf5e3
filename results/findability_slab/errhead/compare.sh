#!/usr/bin/env bash
# The schedule with an error head (results/streets/runs/errhead_schedule_vkitti[_s<seed>], +experiment=synthetic_gt_schedule_errors)
# tested three ways on the same models, paired: the DP on the entropy (the run's own sweep), the DP on the head's map
# (learned_errhead_schedule_vkitti[_s<seed>], utility=errors) and the error oracle (errors_errhead_schedule_vkitti[_s<seed>]);
# against the schedule without the head (dp_schedule_vkitti[_s<seed>]), Welch. Also each model's head probed on 100 test
# frames (benchmarks/error_head.py). Then the same with the head's map in training as well (errtrain_schedule_vkitti*).
# Seeds: the arguments (default 0 1 2 3 4; each needs its runs,
# benchmarks/streets.py runs --only ...).
cd "$(dirname "$0")/../../.." && here=results/findability_slab/errhead
seeds=${*:-0 1 2 3 4}
runs=results/streets/runs
s0() { echo "$1_s{seed}"; }  # the seed-0 runs carry no suffix; results/streets/runs/<name>_s0 links to them
python benchmarks/paired_sweeps.py --gain 1 --over 0 --seeds $seeds --a $(s0 $runs/learned_errhead_schedule_vkitti) \
  --b $(s0 $runs/errhead_schedule_vkitti) > $here/learned_vs_entropy.txt
python benchmarks/paired_sweeps.py --gain 1 --over 0 --seeds $seeds --a $(s0 $runs/errors_errhead_schedule_vkitti) \
  --b $(s0 $runs/errhead_schedule_vkitti) > $here/errors_vs_entropy.txt
python benchmarks/paired_sweeps.py --welch --gain 1 --over 0 --seeds $seeds --a $(s0 $runs/errhead_schedule_vkitti) \
  --b $(s0 $runs/dp_schedule_vkitti) > $here/entropy_vs_schedule.txt
python benchmarks/paired_sweeps.py --welch --gain 1 --over 0 --seeds $seeds --a $(s0 $runs/learned_errhead_schedule_vkitti) \
  --b $(s0 $runs/dp_schedule_vkitti) > $here/learned_vs_schedule.txt
# trained with the head's map too (errtrain_schedule_vkitti[_s<seed>], utility=errors in training and in its own sweep)
python benchmarks/paired_sweeps.py --gain 1 --over 0 --seeds $seeds --a $(s0 $runs/errtrain_schedule_vkitti) \
  --b $(s0 $runs/entropy_errtrain_schedule_vkitti) > $here/errtrain_learned_vs_entropy.txt
python benchmarks/paired_sweeps.py --welch --gain 1 --over 0 --seeds $seeds --a $(s0 $runs/errtrain_schedule_vkitti) \
  --b $(s0 $runs/errhead_schedule_vkitti) > $here/errtrain_vs_errhead.txt
python benchmarks/paired_sweeps.py --gain 1 --over 0 --seeds $seeds --a $(s0 $runs/errors_errtrain_schedule_vkitti) \
  --b $(s0 $runs/errtrain_schedule_vkitti) > $here/errtrain_errors_vs_learned.txt
python - $seeds > $here/targets.txt <<'PY'
import sys
sys.path.insert(0, "benchmarks")
from claims_stats import oracle_fraction, paired, seed_values
seeds = [int(s) for s in sys.argv[1:]]
runs = "results/streets/runs"
for metric in ("3d/moderate/iou0.5/R11", "3d/moderate/iou0.5/R40"):
    print(f"{metric}, seeds {seeds}; gains over 0 curtains, paired, mean [95 % t-interval]")
    for k in (1, 3):
        entropy, learned, oracle = (paired(seed_values(f"{runs}/{m}_s{{seed}}", seeds, k, metric),
                                           seed_values(f"{runs}/{m}_s{{seed}}", seeds, 0, metric))
                                    for m in ("errhead_schedule_vkitti", "learned_errhead_schedule_vkitti", "errors_errhead_schedule_vkitti"))
        print(f"  after {k}: error oracle {oracle}; "
              f"DP on entropy {entropy} ({100 * oracle_fraction(entropy.mean, oracle.mean):.0f} % of it); "
              f"DP on the head's map {learned} ({100 * oracle_fraction(learned.mean, oracle.mean):.0f} %)")
PY
for s in $seeds; do
  f=$here/headprobe_s$s.txt
  [ -s $f ] || OMP_NUM_THREADS=1 python benchmarks/error_head.py --ckpt $runs/errhead_schedule_vkitti_s$s/checkpoints/last.ckpt relief=vkitti > $f
done
tail -n +1 $here/targets.txt $here/errtrain_*.txt $here/learned_vs_entropy.txt $here/errors_vs_entropy.txt $here/entropy_vs_schedule.txt $here/learned_vs_schedule.txt $here/headprobe_s*.txt
