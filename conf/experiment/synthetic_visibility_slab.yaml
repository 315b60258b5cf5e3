# @package _global_
# Beyond the paper: the calibrated visibility-aware utility with the single beam's real visibility. A beam is a
# thin line, not the whole column above each cell it crosses: where it passes a cell at height h above the ground it
# would have hit only a car taller than h, so a car under a beam pitched up over its roof stays unobserved
# (lc_active.visibility, slab model). The ground plane under the vehicle comes from each frame's extrinsics (its
# attitude, as an IMU measures it: conf/data/synthetic.yaml reads them); the car heights are the generator's.
# The calibration is the shipped model's (conf/experiment/synthetic_visibility_calibrated.yaml): in training it is
# kept fixed, as the map the planner reads, while the detector learns.
defaults:
  - synthetic_visibility_calibrated
task_name: synthetic_visibility_slab
beam_visibility: slab
object_height_m: ${data.prepare.generator.car_height}
