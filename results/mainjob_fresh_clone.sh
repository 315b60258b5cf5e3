#!/usr/bin/env bash
# The README's main job from a fresh clone, timed (results/mainjob_fresh_clone.md): clone, install into the clone's
# own virtual environment, run the planner benchmark as a yardstick of the machine's speed, then the main job under
# /usr/bin/time -v (data generated from nothing). Usage: bash results/mainjob_fresh_clone.sh [CLONE_DIR]
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd) && clone=${1:-/tmp/lc_active_fresh}
rm -rf "$clone" && git clone -q "$repo" "$clone" && cd "$clone"
python3 -m venv .venv && . .venv/bin/activate
pip install -q --upgrade pip && pip install -q torch==2.13.0 && pip install -q -e ".[dev]"
python benchmarks/planner.py > yard_before.txt 2>&1
date -u +%FT%TZ > start.txt
/usr/bin/time -v -o time.txt env OMP_NUM_THREADS=1 python -m lc_active.train +experiment=synthetic_3curtains_2cpu > main.log 2>&1
date -u +%FT%TZ > end.txt
python benchmarks/planner.py > yard_after.txt 2>&1
echo "outputs: $(ls -d "$clone"/outputs/synthetic_3curtains_2cpu/*/)"
