"""Re-estimate a trained detector's BatchNorm statistics as population statistics of its training inputs.

    python benchmarks/bn_population.py --ckpt RUN/checkpoints/last.ckpt --out RUN/checkpoints/population_bn.ckpt
                                       [--frames 400] [--batch 16] [overrides ...]

Why: training normalises every BatchNorm layer with the statistics of its batch (2 clouds here, each with its own
curtain count k ~ U{0..K}), and evaluation with running averages of those batch statistics (momentum 0.01). With
two clouds per batch, the batch statistics swing with the batch's mix of curtain counts, and their running
average is not the statistics of any one cloud (it also misses the spread of the batch means), so a cloud with
several curtains is normalised at evaluation unlike anything in training. This script replaces every layer's running
mean and variance by the statistics of the whole training input distribution: it draws clouds as training does
(the first ``--frames`` training frames, k ~ U{0..K} per cloud, curtains planned by the checkpoint itself with its
own statistics), forwards them in batches of ``--batch`` clouds (so that each batch's statistics are close to the
population's) and sets each layer's running statistics to the cumulative average over all batches (PyTorch's
``momentum=None``). The weights are unchanged. It writes a checkpoint that ``lc_active.evaluate`` reads like any
other (``ckpt_path=...``).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import torch
from tqdm import tqdm

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import trained_loop  # noqa: E402

from lc_active.data.scene import collate_scenes  # noqa: E402
from lc_active.pretrained import resolve_checkpoint  # noqa: E402


def population_statistics(detector: torch.nn.Module, clouds: list[tuple[torch.Tensor, int]]) -> None:
    """Set every BatchNorm layer's running mean / variance of ``detector`` to the average of the statistics of the
    batches ``clouds`` ((P, 5) points ``(batch index, x, y, z, feature)``, batch size) in training mode; leaves it
    in eval mode."""
    layers = [m for m in detector.modules() if isinstance(m, torch.nn.modules.batchnorm._BatchNorm)]
    if not layers:
        raise ValueError("the detector has no BatchNorm layer")
    momenta = [m.momentum for m in layers]
    for m in layers:
        m.reset_running_stats()
        m.momentum = None  # cumulative average over the batches
    detector.train()
    with torch.no_grad():
        for points, batch in clouds:
            detector(points, batch)
    detector.eval()
    for m, momentum in zip(layers, momenta):
        m.momentum = momentum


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
    dataset, loop, K = datamodule.scenes.dataset("train"), datamodule.loop, int(cfg.max_curtains)
    n = min(args.frames, len(dataset))
    gen = torch.Generator().manual_seed(args.seed)
    clouds = []
    for start in tqdm(range(0, n, args.batch), desc="training clouds", unit="batch"):
        scenes = collate_scenes([dataset[i] for i in range(start, min(start + args.batch, n))])
        counts = torch.randint(0, K + 1, (len(scenes),), generator=gen)
        steps = loop.run(detector, scenes.depth, scenes.camera, counts, detect_every_step=False, generator=gen, scenes=scenes)
        clouds.append((steps[-1].points, len(scenes)))
    population_statistics(detector, clouds)
    ckpt = torch.load(resolve_checkpoint(args.ckpt), map_location="cpu", weights_only=False)
    ckpt["state_dict"].update({f"detector.{k}": v for k, v in detector.state_dict().items()})
    ckpt["bn_population"] = {"source": str(args.ckpt), "frames": n, "batch": args.batch, "max_curtains": K, "seed": args.seed}
    args.out.parent.mkdir(parents=True, exist_ok=True)
    torch.save(ckpt, args.out)
    print(f"BatchNorm population statistics over {n} training clouds (k ~ U{{0..{K}}}, batches of {args.batch}) -> {args.out}")


if __name__ == "__main__":
    main()
