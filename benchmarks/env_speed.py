"""Control steps per second of the peg-in-hole env: raw MuJoCo vs composer vs TorchRL.

For 1, 2 and 3 pegs, the scripted insertion is recorded once (actions, hole offsets, initial
poses per episode) through the TorchRL env; then the *same* action sequence is replayed,
single-threaded, through

  (a) raw MuJoCo: the compiled model, ``ctrl`` set per control step, ``mj_step(m, d, n_substeps)``
      (the floor: no observation, reward or F/T processing at all);
  (b) the composer environment (``make_composer_env``);
  (c) the TorchRL env (``make_env``), stepped with ``step_and_maybe_reset`` as collectors do.

The workload is contact-rich (every episode inserts), unlike random actions, which lift the
pegs away from the fixture and measure mostly Python overhead. Run:

    OMP_NUM_THREADS=1 python benchmarks/env_speed.py [--episodes 20] [--repeats 5]
"""

from __future__ import annotations

import argparse
import time

import mujoco
import numpy as np
import torch

from aac_rl.envs import PegInHoleConfig, ScriptedInsertion, make_composer_env, make_env
from aac_rl.envs.model import MM

Episode = tuple[np.ndarray, np.ndarray, np.ndarray]  # actions (T, 6), offset (2,) m, qpos0 (6,)


def record(config: PegInHoleConfig, episodes: int, seed: int) -> list[Episode]:
    env = make_env(config, seed=seed)
    policy = ScriptedInsertion(config)
    recorded = []
    for _ in range(episodes):
        rollout = env.rollout(config.episode_steps, policy=policy)
        first = rollout[0]
        qpos0 = np.concatenate([[0.0, 0.0, config.start_height_mm * MM],
                                np.radians(first["observation"][3:6].numpy())])
        offset = first["dr_params"][2:4].numpy().astype(np.float64) * MM
        recorded.append((rollout["action"].numpy(), offset, qpos0))
    return recorded


def bench_raw(config: PegInHoleConfig, recorded: list[Episode]) -> float:
    env = make_composer_env(config)  # keep it alive: its physics owns the model
    m = env.physics.model.ptr  # the very model the envs step
    d = mujoco.MjData(m)
    scale = np.array([config.action_pos_scale_mm * MM] * 3
                     + [np.radians(config.action_rot_scale_deg)] * 3)
    n, inv_dt = config.n_substeps, 1.0 / config.control_timestep_s
    steps = sum(len(a) for a, _, _ in recorded)
    start = time.perf_counter()
    for actions, offset, qpos0 in recorded:
        mujoco.mj_resetData(m, d)
        d.mocap_pos[0, :2] = offset
        d.qpos[:6] = qpos0
        d.act[:6] = qpos0
        target = qpos0.copy()
        for action in actions:
            target += action * scale
            d.ctrl[:6] = (target - d.act[:6]) * inv_dt
            mujoco.mj_step(m, d, n)
    return steps / (time.perf_counter() - start)


def bench_composer(config: PegInHoleConfig, recorded: list[Episode], seed: int) -> float:
    env = make_composer_env(config, seed=seed)
    steps = sum(len(a) for a, _, _ in recorded)
    start = time.perf_counter()
    for actions, _, _ in recorded:
        env.reset()
        for action in actions:
            env.step(action)
    return steps / (time.perf_counter() - start)


def bench_torchrl(config: PegInHoleConfig, recorded: list[Episode], seed: int) -> float:
    env = make_env(config, seed=seed)
    actions = [torch.from_numpy(a) for a, _, _ in recorded]
    steps = sum(len(a) for a in actions)
    td = env.reset()
    start = time.perf_counter()
    for episode in actions:
        for action in episode:
            td["action"] = action
            _, td = env.step_and_maybe_reset(td)
    return steps / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--repeats", type=int, default=5, help="best of N timings")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    torch.set_num_threads(1)
    print(f"{'pegs':>4} {'raw MuJoCo':>11} {'composer':>9} {'TorchRL':>8}   "
          f"{'composer/raw':>12} {'TorchRL/raw':>11}   (control steps/s, best of "
          f"{args.repeats}, {args.episodes} scripted episodes)")
    for n_pegs in (1, 2, 3):
        config = PegInHoleConfig(n_pegs=n_pegs)
        recorded = record(config, args.episodes, args.seed)
        # Interleaved, best of N: on a shared machine, load spikes hit all three alike.
        raw = comp = trl = 0.0
        for _ in range(args.repeats):
            raw = max(raw, bench_raw(config, recorded))
            comp = max(comp, bench_composer(config, recorded, args.seed))
            trl = max(trl, bench_torchrl(config, recorded, args.seed))
        print(f"{n_pegs:>4} {raw:>11.0f} {comp:>9.0f} {trl:>8.0f}   "
              f"{comp / raw:>12.2f} {trl / raw:>11.2f}")


if __name__ == "__main__":
    main()
