"""Re-estimate a trained detector's BatchNorm statistics as population statistics of its training inputs.

    python benchmarks/bn_population.py --ckpt RUN/checkpoints/last.ckpt --out RUN/checkpoints/population_bn.ckpt
                                       [--frames 400] [--batch 16] [overrides ...]

The post hoc form of ``bn_statistics=population`` (``lc_active/callbacks/population_bn.py``, which says why): it
replaces every BatchNorm layer's running mean and variance of a finished run's checkpoint by the average statistics
of its training inputs (``--frames`` training frames spread evenly over the split, k ~ U{0..K} per cloud, curtains planned by the
checkpoint itself with its own statistics, batches of ``--batch`` clouds). The weights are unchanged. It writes a
checkpoint that ``lc_active.evaluate`` reads like any other (``ckpt_path=...``).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import torch

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import trained_loop  # noqa: E402

from lc_active.callbacks.population_bn import population_statistics, training_clouds  # noqa: E402
from lc_active.pretrained import resolve_checkpoint  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--ckpt", required=True, help="a training run's checkpoint (or a shipped model's name)")
    parser.add_argument("--out", required=True, type=Path, help="the checkpoint to write")
    parser.add_argument("--frames", type=int, default=400, help="training frames the statistics are taken over")
    parser.add_argument("--batch", type=int, default=16, help="clouds per batch")
    parser.add_argument("--seed", type=int, default=0, help="random source of the curtain counts")
    parser.add_argument("overrides", nargs="*", default=["+experiment=synthetic_3curtains"])
    args = parser.parse_args()
    torch.set_num_threads(1)
    cfg, datamodule, detector = trained_loop(args.overrides, args.ckpt, "/tmp/bn_population")
    datamodule.setup("fit")
    dataset, K = datamodule.scenes.dataset("train"), int(cfg.max_curtains)
    n = min(args.frames, len(dataset))
    population_statistics(detector, training_clouds(detector, datamodule.loop, dataset, K, n, args.batch, args.seed))
    ckpt = torch.load(resolve_checkpoint(args.ckpt), map_location="cpu", weights_only=False)
    ckpt["state_dict"].update({f"detector.{k}": v for k, v in detector.state_dict().items()})
    ckpt["bn_population"] = {"source": str(args.ckpt), "frames": n, "batch": args.batch, "max_curtains": K, "seed": args.seed}
    args.out.parent.mkdir(parents=True, exist_ok=True)
    torch.save(ckpt, args.out)
    print(f"BatchNorm population statistics over {n} training clouds (k ~ U{{0..{K}}}, batches of {args.batch}) -> {args.out}")


if __name__ == "__main__":
    main()
