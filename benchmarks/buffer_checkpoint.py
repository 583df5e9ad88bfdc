"""Replay-buffer checkpoint: bytes on disk and seconds to save and load, the population buffer
(`make_population_replay_buffer`, which saves the steps written so far) against the same
TorchRL buffer without its hooks (TorchRL saves a tensor storage whole, capacity included).

A population of ``--runs`` at ``--capacity`` transitions per run (the study: 5 runs, 1e6, the
paper's buffer) holding ``--frames`` frames per run, with the transition keys the trainer
stores (observation 12, action 6, reward, done flags, next observation); each buffer saved to
and loaded from a temporary folder ``--repeats`` times, the minimum reported.

    python benchmarks/buffer_checkpoint.py                       # 1.5e4 frames, the reduced study
    python benchmarks/buffer_checkpoint.py --frames 100000       # the paper's 1e5
"""

from __future__ import annotations

import argparse
import shutil
import tempfile
import time
from pathlib import Path

import torch
from tensordict import TensorDict
from torchrl.data import LazyTensorStorage, ReplayBuffer

from aac_rl.train.replay import PerRunSampler, make_population_replay_buffer


def _transitions(runs: int, frames: int) -> TensorDict:
    shape = (runs, frames)

    def flag():
        return torch.zeros(*shape, 1, dtype=torch.bool)

    return TensorDict({
        "observation": torch.randn(*shape, 12),
        "action": torch.randn(*shape, 6),
        "next": {"observation": torch.randn(*shape, 12), "reward": torch.randn(*shape, 1),
                 "done": flag(), "terminated": flag()},
    }, batch_size=shape)


def _bytes(folder: Path) -> int:
    return sum(f.stat().st_size for f in folder.rglob("*") if f.is_file())


def _measure(make, data: TensorDict, repeats: int) -> tuple[int, float, float]:
    buffer = make()
    buffer.extend(data)
    root = Path(tempfile.mkdtemp())
    saves, loads = [], []
    try:
        for i in range(repeats):
            folder = root / f"buffer{i}"
            start = time.perf_counter()
            buffer.dumps(folder)
            saves.append(time.perf_counter() - start)
            fresh = make()
            start = time.perf_counter()
            fresh.loads(folder)
            loads.append(time.perf_counter() - start)
            assert len(fresh) == len(buffer)
        return _bytes(root / "buffer0"), min(saves), min(loads)
    finally:
        shutil.rmtree(root)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--capacity", type=int, default=1_000_000, help="transitions per run")
    parser.add_argument("--frames", type=int, default=15_000, help="frames per run written")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    torch.set_num_threads(1)
    data = _transitions(args.runs, args.frames)

    def ours():
        return make_population_replay_buffer(args.capacity, 256, args.runs)

    def torchrl_whole():
        return ReplayBuffer(storage=LazyTensorStorage(args.capacity * args.runs, ndim=2),
                            sampler=PerRunSampler(), batch_size=256, dim_extend=1)

    print(f"{args.runs} runs x {args.capacity:.0e} transitions, {args.frames} frames per run "
          f"written; min of {args.repeats}")
    print(f"{'buffer':<28}{'MB on disk':>12}{'save s':>10}{'load s':>10}")
    results = {}
    for name, make in (("population (filled steps)", ours),
                       ("TorchRL storage whole", torchrl_whole)):
        results[name] = _measure(make, data, args.repeats)
        size, save, load = results[name]
        print(f"{name:<28}{size / 1e6:>12.1f}{save:>10.2f}{load:>10.2f}")
    (a, sa, la), (b, sb, lb) = results.values()
    print(f"ratio whole / filled: disk {b / a:.0f}x, save {sb / sa:.1f}x, load {lb / la:.1f}x")


if __name__ == "__main__":
    main()
