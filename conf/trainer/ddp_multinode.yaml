# Multi-node DDP under SLURM: combine with `hydra/launcher=submitit_slurm` (pip install ".[launchers]"),
# e.g. `python -m lc_active.train -m +experiment=vkitti_3curtains trainer=ddp_multinode trainer.num_nodes=2
#       hydra/launcher=submitit_slurm hydra.launcher.nodes=2 hydra.launcher.tasks_per_node=4 hydra.launcher.gpus_per_node=4`
defaults:
  - ddp
  - _self_
devices: 4
num_nodes: 2
