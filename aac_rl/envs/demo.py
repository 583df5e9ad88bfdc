"""What the ``aac-rl`` CLI shows of the simulator: a scripted-insertion demo (with video) and
the F/T traces of the paper's Fig. 2. Pure functions with keyword arguments; no printing."""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import Any

import numpy as np
import torch

from aac_rl.envs.config import PegInHoleConfig
from aac_rl.envs.factory import make_env
from aac_rl.envs.scripted import ScriptedInsertion


def run_scripted_demo(config: PegInHoleConfig, episodes: int, seed: int,
                      video_path: str | None = None, camera: str = "front") -> dict[str, Any]:
    """Run :class:`ScriptedInsertion` for ``episodes`` episodes.

    Returns ``success_rate``, ``mean_return``, ``mean_steps`` and ``peak_force`` (mean over
    episodes of the episode's largest contact force, N). With ``video_path``, the first
    episode is rendered through EGL (``camera``, 240x320) and written as an mp4: ``front`` and
    ``close`` look at the fixture, the arm adds ``robot/cell`` (the whole IRB 4600 in its cell).
    """
    if episodes < 1:
        raise ValueError(f"episodes={episodes} is outside its allowed range [1, inf)")
    env = make_env(config, seed=seed)
    model = env.base_env.composer_env.physics.model
    cameras = [model.id2name(i, "camera") for i in range(model.ncam)]
    if camera not in cameras:
        env.close()
        raise ValueError(f"camera={camera!r} is invalid for robot={config.robot!r}; "
                         f"allowed: {cameras}")
    policy = ScriptedInsertion(config)
    frames: list[np.ndarray] = []
    successes, returns, steps, peaks = [], [], [], []
    with torch.no_grad():
        for episode in range(episodes):
            record = video_path is not None and episode == 0
            if record:
                frames.append(env.base_env.render(camera_id=camera))
            rollout = env.rollout(
                config.episode_steps, policy=policy,
                callback=(lambda env, td: frames.append(env.base_env.render(camera_id=camera)))
                if record else None)
            successes.append(bool(rollout["next", "success"][-1]))
            returns.append(float(rollout["next", "reward"].sum()))
            steps.append(rollout.shape[0])
            peaks.append(float(rollout["next", "max_force"].max()))
    if video_path is not None:
        import imageio.v2 as imageio

        imageio.mimwrite(video_path, frames, fps=round(1 / config.control_timestep_s))
    return {
        "success_rate": float(np.mean(successes)),
        "mean_return": float(np.mean(returns)),
        "mean_steps": float(np.mean(steps)),
        "peak_force": float(np.mean(peaks)),
        "episodes": episodes,
        "video_path": video_path,
    }


def plot_ft_traces(path: str, *, clearances_mm: Sequence[float] = (0.5, 1.0, 1.5),
                   frictions: Sequence[float] = (0.5, 1.0),
                   config: PegInHoleConfig | None = None, seed: int = 0) -> str:
    """Paper Fig. 2: F/T traces of the scripted PD insertion, one episode per clearance
    (columns) and friction (line colour), force and torque components in rows. Writes one
    PNG to ``path`` and returns it."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    base = config or PegInHoleConfig()
    fig, axes = plt.subplots(2, len(clearances_mm), figsize=(4.2 * len(clearances_mm), 6.4),
                             sharex=True, squeeze=False)
    styles = ("-", "--", ":")
    for col, clearance in enumerate(clearances_mm):
        colors = plt.cm.viridis(np.linspace(0.0, 0.8, len(frictions)))
        for friction, color in zip(frictions, colors):
            config = dataclasses.replace(base, clearance_mm=clearance, friction=friction)
            with torch.no_grad():
                rollout = make_env(config, seed=seed).rollout(
                    config.episode_steps, policy=ScriptedInsertion(config))
            obs = rollout["next", "observation"].numpy()
            t = np.arange(1, len(obs) + 1) * config.control_timestep_s
            for k, axis in enumerate("xyz"):
                axes[0, col].plot(t, obs[:, 6 + k], styles[k], color=color,
                                  label=f"F{axis}, friction {friction:g}")
                axes[1, col].plot(t, obs[:, 9 + k], styles[k], color=color,
                                  label=f"T{axis}, friction {friction:g}")
        axes[0, col].set_title(f"clearance {clearance:g} mm")
        axes[1, col].set_xlabel("time (s)")
    axes[0, 0].set_ylabel("force (N)")
    axes[1, 0].set_ylabel("torque (Nm)")
    axes[0, -1].legend(fontsize=7)
    axes[1, -1].legend(fontsize=7)
    fig.suptitle(f"Scripted PD insertion, {base.n_pegs} peg(s): F/T at the flange "
                 f"(contact load on the pegs)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
