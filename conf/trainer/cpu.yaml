# Single-process CPU training (laptop / CI scale).
_target_: lightning.pytorch.Trainer
default_root_dir: ${paths.output_dir}
accelerator: cpu
devices: 1
max_steps: 1500
max_epochs: -1
check_val_every_n_epoch: 1
limit_val_batches: 1.0
gradient_clip_val: 10.0   # global-norm clipping as in the paper
log_every_n_steps: 10
num_sanity_val_steps: 0
deterministic: false
enable_progress_bar: true
fast_dev_run: false      # true = one train, val and test batch (smoke test)
