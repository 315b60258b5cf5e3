"""Two-process DDP on CPU (gloo) through the real entry point."""

import os
import re
import subprocess
import sys

import pytest


@pytest.mark.slow
def test_ddp_cpu_both_ranks_generate_curtains_and_eval_counts_each_frame_once(smoke_data, tmp_path):
    cmd = [sys.executable, "-m", "lc_active.train", "+experiment=smoke", "trainer=ddp_cpu", f"data.train_dataset.root={smoke_data}",
           "trainer.max_steps=2", "~callbacks.val_sweep", "trainer.limit_val_batches=0", f"hydra.run.dir={tmp_path}"]
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=600, env={**os.environ, "WANDB_MODE": "disabled"})
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-3000:]
    log = out.stdout + out.stderr
    generated = {int(r): int(n) for r, n in re.findall(r"\[rank (\d)\] generated (\d+) training curtains", log)}
    assert set(generated) == {0, 1} and all(n > 0 for n in generated.values())
    # 3 test frames over 2 ranks: the distributed sampler pads to 4, the sweep must count 3
    table = (tmp_path / "sweep_test.md").read_text()
    assert "3 frames" in table
