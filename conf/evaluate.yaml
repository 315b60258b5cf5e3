# Evaluate a checkpoint: python -m lc_active.evaluate ckpt_path=PATH [+experiment=NAME] [planner=...]
#   [eval_curtains=10] [noise=paper10] [data=...]. Runs the test-set sweep, the noise sweep, the timing
# study and the figures (callbacks=full). The model/sensor/data groups must match the checkpoint's run.
defaults:
  - train
  - override callbacks: full
  - _self_
task_name: evaluate
ckpt_path: ???
