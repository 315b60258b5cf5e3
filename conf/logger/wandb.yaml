# Weights & Biases, offline by default (no login needed); upload later with `wandb sync <run dir>/wandb/offline-run-*`.
wandb:
  _target_: lightning.pytorch.loggers.WandbLogger
  project: lc_active
  name: ${task_name}
  save_dir: ${paths.output_dir}
  offline: true
