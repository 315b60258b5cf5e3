# @package _global_
# A tiny end-to-end run (tests and first look): 12 synthetic frames at quarter resolution, a few steps.
defaults:
  - synthetic_3curtains
task_name: smoke
data:
  batch_size: 2
  num_workers: 0
  train_dataset: {root: "${paths.output_dir}/smoke_data"}
  prepare:
    splits:
      train: {frames: 6, seed: 0}
      val: {frames: 2, seed: 1}
      test: {frames: 4, seed: 2}
trainer:
  max_steps: 4
  limit_val_batches: 1
eval_curtains: 2
