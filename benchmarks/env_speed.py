"""Control steps per second of the peg-in-hole env: raw MuJoCo vs composer vs TorchRL, for both
robots and every action mode.

Per case (robot, action mode, pegs) one workload is recorded through the TorchRL env — the
scripted insertion (contact-rich: every episode inserts) in the pose-target modes, seeded
uniform random actions in ``joint_pd`` (which has no scripted policy) — together with what the
robot's controller made of each action; then the same episodes are replayed, single-threaded,
through

  (a) raw MuJoCo: the compiled model with the recorded actuator inputs, ``mj_step(m, d, n)``
      per control step; for the arm's task-space impedance modes the same control law
      (``TaskSpaceImpedance``) between ``mj_step1`` and ``mj_step2`` of every physics step,
      on the recorded equilibrium poses. The floor: no observation, F/T, reward or safety work;
  (b) the composer environment (``make_composer_env``);
  (c) the TorchRL env (``make_env``), stepped with ``step_and_maybe_reset`` as collectors do.

Run (about 5 minutes on 2 cores; ``--episodes 5 --repeats 2`` for a quick look):

    OMP_NUM_THREADS=1 python benchmarks/env_speed.py [--episodes 20] [--repeats 5]
"""

from __future__ import annotations

import argparse
import time
from typing import NamedTuple

import mujoco
import numpy as np
import torch

from aac_rl.envs import PegInHoleConfig, ScriptedInsertion, make_composer_env, make_env
from aac_rl.envs.robots.impedance import TaskSpaceImpedance
from aac_rl.envs.robots.irb4600 import HOME_Q

CASES: tuple[tuple[str, str, int], ...] = (
    ("cartesian", "delta_pose", 1), ("cartesian", "delta_pose", 2),
    ("cartesian", "delta_pose", 3), ("cartesian", "residual_force", 1),
    ("cartesian", "residual_additive", 1),
    ("irb4600", "joint_pd", 1), ("irb4600", "impedance", 1), ("irb4600", "impedance", 2),
    ("irb4600", "impedance", 3), ("irb4600", "residual_force", 1),
    ("irb4600", "residual_additive", 1),
)


class Episode(NamedTuple):
    actions: np.ndarray
    """(T, action size): what the policy sent."""
    inputs: np.ndarray
    """(T, ...): per control step the actuator ctrl (servo robots) or the impedance
    equilibrium (site pose) the controller was given."""
    qpos: np.ndarray
    act: np.ndarray
    mocap_pos: np.ndarray
    start: np.ndarray
    """The impedance equilibrium at reset (unused for servo robots)."""


def _impedance(env) -> TaskSpaceImpedance | None:
    return getattr(env.task.robot, "impedance", None)


def record(config: PegInHoleConfig, episodes: int, seed: int) -> list[Episode]:
    env = make_env(config, seed=seed)
    composer_env = env.base_env.composer_env
    data = composer_env.physics.data
    impedance = _impedance(composer_env)
    if config.action_mode == "joint_pd":
        generator = torch.Generator().manual_seed(seed)
        shape = env.action_spec.shape

        def policy(td):
            return td.set("action", torch.rand(shape, generator=generator) * 2 - 1)
    else:
        policy = ScriptedInsertion(config)
    recorded = []
    for _ in range(episodes):
        td = env.reset()
        qpos, act, mocap = data.qpos.copy(), data.act.copy(), data.mocap_pos.copy()
        start = impedance.goal.copy() if impedance is not None else np.zeros(0)
        inputs = []

        def keep(env, td, impedance=impedance):
            inputs.append(impedance.goal.copy() if impedance is not None
                          else data.ctrl.copy())

        rollout = env.rollout(config.episode_steps, policy=policy, tensordict=td,
                              auto_reset=False, callback=keep)
        recorded.append(Episode(rollout["action"].numpy(), np.array(inputs), qpos, act, mocap,
                                start))
    return recorded


def bench_raw(config: PegInHoleConfig, recorded: list[Episode]) -> float:
    env = make_composer_env(config)  # keep it alive: its physics owns the model
    m = env.physics.model.ptr  # the very model the envs step
    d = mujoco.MjData(m)
    n = config.n_substeps
    impedance = None
    if _impedance(env) is not None:
        site = env.physics.model.name2id("robot/wrist", "site")
        impedance = TaskSpaceImpedance(m, d, site, config, rest_q=np.array(HOME_Q))
    steps = sum(len(e.actions) for e in recorded)
    start = time.perf_counter()
    for episode in recorded:
        mujoco.mj_resetData(m, d)
        d.qpos[:], d.act[:], d.mocap_pos[:] = episode.qpos, episode.act, episode.mocap_pos
        if impedance is None:
            for ctrl in episode.inputs:
                d.ctrl[:] = ctrl
                mujoco.mj_step(m, d, n)
            continue
        impedance.reset(episode.start)
        mujoco.mj_forward(m, d)
        for goal in episode.inputs:
            impedance.set_target(goal, None)
            for k in range(n):
                mujoco.mj_step1(m, d)
                impedance.control(k)
                mujoco.mj_step2(m, d)
    return steps / (time.perf_counter() - start)


def bench_composer(config: PegInHoleConfig, recorded: list[Episode], seed: int) -> float:
    env = make_composer_env(config, seed=seed)
    steps = sum(len(e.actions) for e in recorded)
    start = time.perf_counter()
    for episode in recorded:
        env.reset()
        for action in episode.actions:
            env.step(action)
    return steps / (time.perf_counter() - start)


def bench_torchrl(config: PegInHoleConfig, recorded: list[Episode], seed: int) -> float:
    env = make_env(config, seed=seed)
    actions = [torch.from_numpy(e.actions) for e in recorded]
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
    print(f"{'robot':>9} {'action mode':>17} {'pegs':>4} {'raw MuJoCo':>11} {'composer':>9} "
          f"{'TorchRL':>8}   {'composer/raw':>12} {'TorchRL/raw':>11} {'TorchRL us/step':>15}"
          f"   (control steps/s, best of {args.repeats}, {args.episodes} episodes)")
    for robot, action_mode, n_pegs in CASES:
        config = PegInHoleConfig(robot=robot, action_mode=action_mode, n_pegs=n_pegs)
        recorded = record(config, args.episodes, args.seed)
        # Interleaved, best of N: on a shared machine, load spikes hit all three alike.
        raw = comp = trl = 0.0
        for _ in range(args.repeats):
            raw = max(raw, bench_raw(config, recorded))
            comp = max(comp, bench_composer(config, recorded, args.seed))
            trl = max(trl, bench_torchrl(config, recorded, args.seed))
        print(f"{robot:>9} {action_mode:>17} {n_pegs:>4} {raw:>11.0f} {comp:>9.0f} {trl:>8.0f}   "
              f"{comp / raw:>12.2f} {trl / raw:>11.2f} {1e6 / trl:>15.0f}", flush=True)


if __name__ == "__main__":
    main()
