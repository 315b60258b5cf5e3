#!/usr/bin/env bash
# Does a prior map p0(cell) (where training cars stand) aim curtains at the cars the single beam missed? One
# controlled change at a time on the GT-mixed model (results/streets/runs/mixfrozen_vkitti, seed 0), three DP
# curtains with curtain memory, 200 test frames (evaluation only; the map: benchmarks/prior_occupancy.py
# --frames 400 --map results/findability_slab/prior_map_vkitti.pt).
cd "$(dirname "$0")/../../.." && export OMP_NUM_THREADS=1 WANDB_MODE=disabled
ckpt=results/streets/runs/mixfrozen_vkitti/checkpoints/last.ckpt
slab="utility=visibility beam_visibility=slab occlusion=true"
run() {  # name, then overrides and --planners
  out=results/findability_slab/prior_map/$1.txt; shift
  [ -s $out ] || python benchmarks/curtain_diagnostics.py --ckpt $ckpt --frames 200 --curtains 3 curtain_memory=true "$@" \
    > $out.part 2> $out.log && mv $out.part $out
}
run entropy --planners dp random
run slab_p0 $slab prior_occupancy=0.00047 --planners dp
run slab_map $slab prior_occupancy=results/findability_slab/prior_map_vkitti.pt --planners dp
run column_map utility=visibility prior_occupancy=results/findability_slab/prior_map_vkitti.pt --planners dp
