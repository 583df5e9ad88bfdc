"""From Hydra configuration to one validated description of a run.

The YAML files in ``configs/`` choose presets (``algo=aac``, ``env=dual``, ``setting=f10_c1``);
the full set of keys of each group comes from the typed dataclasses of the package itself
(``PegInHoleConfig``, ``RandomizationConfig``, ``ActorCriticConfig``, ``AdInfoHRLConfig``,
``RunConfig``), registered here as Hydra base nodes. So every default has one home, Hydra's
struct mode rejects unknown keys by name, and the dataclasses' own validation names the field
and the allowed range — all before an environment or a network is built.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import torch
from hydra import compose, initialize_config_dir
from hydra.core.config_store import ConfigStore
from hydra.core.global_hydra import GlobalHydra
from omegaconf import DictConfig, OmegaConf

from aac_rl.agents import ActorCriticConfig
from aac_rl.envs import PAPER_SETTINGS, PegInHoleConfig, RandomizationConfig
from aac_rl.hrl import AdInfoHRLConfig
from aac_rl.validation import check_choice, check_int, check_range, from_mapping

AlgorithmConfig = ActorCriticConfig | AdInfoHRLConfig

LOGGER_BACKENDS = ("csv", "wandb", "tensorboard", "none")


@dataclass
class RunConfig:
    """Run-level settings (the top-level keys of ``configs/train.yaml``)."""

    seed: int = 0
    """The seed of a single run (ignored when ``seeds`` is given)."""
    seeds: list[int] | None = None
    """Train these seeds as one population in one process (``seeds=[0,1,2,3,4]``); each
    member writes a single run's folder, ``<output_dir>/seed<s>``. With ``init_from`` a
    population folder, each member starts from that population's member of its seed."""
    weights_seed_offset: int = 0
    """The run of seed ``s`` draws its networks' initial weights under seed ``s`` + this, and
    every other random draw under ``s``: its environments' seeds, random start actions,
    exploration-noise and minibatch draws are exactly those of the run of seed ``s`` with offset
    0 (what the policy makes of them differs with its weights). It separates what a seed's
    outcome follows (``seed=3 weights_seed_offset=-3``: seed 3's data, seed 0's weights). 0: one
    seed for both."""
    total_frames: int = 100_000
    """Environment frames collected in the whole run (paper: 1e5)."""
    frames_per_batch: int = 10
    """Frames the collector gathers between two rounds of updates."""
    utd_ratio: float = 1.0
    """Gradient updates per collected frame (paper: 1)."""
    buffer_size: int = 1_000_000
    eval_every: int = 1_000
    """Evaluate the deterministic policy every this many frames (paper: 1e3)."""
    eval_episodes: int = 10
    checkpoint_every: int = 10_000
    """Checkpoint every this many frames (and at the end). Each checkpoint also ends the
    training episode in flight, so that a resumed run is identical to an uninterrupted one."""
    save_replay_buffer: bool = True
    """Store the replay buffer with each checkpoint: needed for an exact resume."""
    init_from: str | None = None
    """Checkpoint (file or run folder) whose agent is re-trained here (transfer learning); such a
    run acts with the loaded policy from its first frame, without the algorithm's random start
    frames."""
    transfer_learning_starts: int = 0
    """With ``init_from``: frames the loaded policy collects on the new task (with its
    exploration noise) before the first update, so that the first updates see the source
    policy's own transitions instead of a near-empty buffer. 0: updates start with the first
    full batch."""
    transfer_critic_warmup: int = 0
    """With ``init_from``: the first this many updates step the critic(s) only, the loaded
    actor (adInfoHRL: its option policies; its option network trains on its own schedule)
    frozen, so that the policy first follows a critic refitted on the new task rather than the
    source task's; targets and snapshots keep following the critics. 0: the actor steps from
    the first update."""
    output_dir: str = "runs/default"
    device: str = "cpu"
    """Where the networks, their updates and the replay buffer live (``cpu``, ``cuda``,
    ``cuda:1``, ...); the environments always step on the CPU."""
    progress: bool = True

    def __post_init__(self) -> None:
        check_int("seed", self.seed, 0)
        if self.seeds is not None:
            self.seeds = list(self.seeds)
            if not self.seeds:
                raise ValueError("seeds=[] is invalid; allowed: a non-empty list of ints >= 0")
            for seed in self.seeds:
                check_int("seeds", seed, 0)
            if len(set(self.seeds)) != len(self.seeds):
                repeated = sorted({s for s in self.seeds if self.seeds.count(s) > 1})
                raise ValueError(
                    f"seeds={self.seeds} repeats {repeated}; allowed: distinct ints >= 0 "
                    "(two members with one seed would be the same run)"
                )
        # Every member's weights seed s + offset must be a seed too (an int >= 0).
        check_int("weights_seed_offset", self.weights_seed_offset, -min(self.seeds or [self.seed]))
        if self.weights_seed_offset and self.init_from is not None:
            raise ValueError(
                f"weights_seed_offset={self.weights_seed_offset} has no effect with init_from "
                "(a re-train loads its initial weights); allowed with it: 0"
            )
        check_device("device", self.device)
        for name in ("total_frames", "frames_per_batch", "buffer_size", "eval_every"):
            check_int(name, getattr(self, name), 1)
        check_int("eval_episodes", self.eval_episodes, 0)
        check_range("utd_ratio", self.utd_ratio, 0.0, low_open=True)
        check_int("checkpoint_every", self.checkpoint_every, 1)
        for name, what in (("transfer_learning_starts", "delays a re-train's first update"),
                           ("transfer_critic_warmup", "freezes a re-train's loaded actor")):
            check_int(name, getattr(self, name), 0)
            if getattr(self, name) and self.init_from is None:
                raise ValueError(f"{name}={getattr(self, name)} needs init_from (it {what}); "
                                 "allowed without it: 0")
        if self.checkpoint_every % self.frames_per_batch:
            raise ValueError(
                f"checkpoint_every={self.checkpoint_every} is invalid; allowed: a multiple of "
                f"frames_per_batch ({self.frames_per_batch})"
            )
        for name in ("save_replay_buffer", "progress"):
            check_choice(name, getattr(self, name), (False, True))
        for name in ("output_dir", "init_from"):
            value = getattr(self, name)
            if not (isinstance(value, str) and value or value is None and name == "init_from"):
                raise ValueError(f"{name}={value!r} is invalid; allowed: a non-empty string")


def check_device(name: str, device: object) -> None:
    """A device torch knows and this machine has (``cpu``, ``cuda``, ``cuda:N``, ``mps``)."""
    try:
        parsed = torch.device(device)  # type: ignore[arg-type]
    except (RuntimeError, TypeError):
        raise ValueError(
            f"{name}={device!r} is invalid; allowed: a torch device such as 'cpu' or 'cuda:0'"
        ) from None
    if parsed.type == "cuda":
        available = torch.cuda.device_count()
        if parsed.index is not None and parsed.index >= available or not available:
            raise ValueError(
                f"{name}={device!r} is unavailable: this machine has {available} CUDA "
                "device(s); use device=cpu"
            )
    elif parsed.type == "mps" and not torch.backends.mps.is_available():
        raise ValueError(f"{name}={device!r} is unavailable on this machine; use device=cpu")
    elif parsed.type not in ("cpu", "cuda", "mps"):
        raise ValueError(f"{name}={device!r} is invalid; allowed: cpu, cuda, cuda:N or mps")


@dataclass
class LoggerConfig:
    backend: str = "csv"
    """One of csv, wandb, tensorboard, none. Metrics also always go to ``metrics.jsonl``."""
    project: str = "aac_rl"
    mode: str = "offline"
    """wandb mode; offline by default so a run never waits for a login or a network."""

    def __post_init__(self) -> None:
        check_choice("logger.backend", self.backend, LOGGER_BACKENDS)
        check_choice("logger.mode", self.mode, ("offline", "online", "disabled"))


@dataclass
class Experiment:
    """Everything one training run needs, validated."""

    run: RunConfig
    env: PegInHoleConfig
    randomization: RandomizationConfig | None
    algo: AlgorithmConfig
    logger: LoggerConfig = field(default_factory=LoggerConfig)

    def __post_init__(self) -> None:
        if not self.algo.trains_populations and self.run.seeds and len(self.run.seeds) > 1:
            raise ValueError(
                f"seeds={self.run.seeds}: algo={self.algo.algo} trains one seed per process (its "
                "option actor is not stacked over runs); give one seed, or run a suite"
            )

    @classmethod
    def from_config(cls, cfg: DictConfig | Mapping[str, Any]) -> Experiment:
        data = _as_dict(cfg)
        env = dict(data.pop("env"))
        randomization = env.pop("randomization", None) or {}
        randomization = {k: v for k, v in randomization.items() if v is not None}
        algo = data.pop("algo")
        logger = data.pop("logger")
        data.pop("resume", None)
        return cls(
            run=from_mapping(RunConfig, data),
            env=PegInHoleConfig.from_dict(env),
            randomization=RandomizationConfig.from_dict(randomization) if randomization else None,
            algo=algorithm_config_from_dict(algo),
            logger=from_mapping(LoggerConfig, logger),
        )


    @property
    def is_population(self) -> bool:
        """Trained through ``seeds=[...]``: its members live in subfolders of ``output_dir``."""
        return self.run.seeds is not None

    def members(self) -> list[Experiment]:
        """The single runs this experiment trains: itself for ``seed=``, and for ``seeds=``
        one per seed, each with its own ``seed`` and folder ``<output_dir>/seed<s>``."""
        if self.run.seeds is None:
            return [self]
        return [
            dataclasses.replace(
                self,
                run=dataclasses.replace(
                    self.run,
                    seed=seed,
                    seeds=None,
                    output_dir=str(Path(self.run.output_dir) / member_folder(seed)),
                    init_from=_member_source(self.run.init_from, seed),
                ),
            )
            for seed in self.run.seeds
        ]

    def to_config(self) -> DictConfig:
        """The inverse of :meth:`from_config`: what a run folder's ``config.yaml`` holds."""
        env = _plain(self.env)
        env["randomization"] = _plain(self.randomization or RandomizationConfig())
        return OmegaConf.create(
            {**_plain(self.run), "env": env, "algo": _plain(self.algo),
             "logger": _plain(self.logger), "resume": None}
        )


def member_folder(seed: int) -> str:
    """The folder of the member of seed ``seed`` inside a population's ``output_dir``."""
    return f"seed{seed}"


def _member_source(init_from: str | None, seed: int) -> str | None:
    """A population's ``init_from``: a population folder hands each member its same-seed
    member; a single run's folder or checkpoint is every member's source."""
    if init_from is None:
        return None
    member = Path(init_from) / member_folder(seed)
    return str(member) if member.is_dir() else init_from


def algorithm_config_from_dict(data: Mapping[str, Any]) -> AlgorithmConfig:
    """Pick the algorithm family from the ``algo`` key and validate the rest through it."""
    name = data.get("algo")
    if name == "adinfohrl":
        return AdInfoHRLConfig.from_dict(data)
    if name in ("ddpg", "td3", "aac"):
        return ActorCriticConfig.from_dict(data)
    raise ValueError(f"algo.algo={name!r} is not one of ('ddpg', 'td3', 'aac', 'adinfohrl')")


def config_dir() -> Path:
    """The ``configs/`` folder (``aac_rl/configs`` links to it, so installs carry it)."""
    return Path(str(resources.files("aac_rl") / "configs"))


def seed_label(seed: int, seeds: Sequence[int] | None) -> str:
    """``seed3`` for a single run, ``seeds0-1-2`` for a population: the default run folder's
    last part (the ``${seed_label:${seed},${seeds}}`` resolver of ``configs/train.yaml``)."""
    if seeds is None:
        return f"seed{seed}"
    return "seeds" + "-".join(str(s) for s in seeds)


def register_base_configs() -> None:
    """Register the dataclass defaults as the Hydra base node of each config group."""
    OmegaConf.register_new_resolver("seed_label", seed_label, replace=True)
    store = ConfigStore.instance()
    env_defaults = _plain(PegInHoleConfig())
    env_defaults["randomization"] = _plain(RandomizationConfig())
    store.store(group="env", name="_base", node=env_defaults)
    store.store(group="algo", name="_actor_critic", node=_plain(ActorCriticConfig(algo="aac")))
    store.store(group="algo", name="_adinfohrl", node=_plain(AdInfoHRLConfig()))
    store.store(name="_run", node=_plain(RunConfig()))
    store.store(group="logger", name="_base", node=_plain(LoggerConfig()))
    for name, (friction, clearance_mm) in PAPER_SETTINGS.items():
        store.store(
            group="setting",
            name=name,
            node={"friction": friction, "clearance_mm": clearance_mm},
            package="env",
        )


def load_config(config_name: str, overrides: Sequence[str] = ()) -> DictConfig:
    """Compose ``configs/<config_name>.yaml`` with command-line style ``key=value`` overrides."""
    register_base_configs()
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(config_dir()), version_base=None):
        return compose(config_name=config_name, overrides=list(overrides))


def _plain(config: Any) -> dict[str, Any]:
    """A dataclass as plain YAML-able values (tuples become lists)."""
    return OmegaConf.to_container(OmegaConf.create(_tuples_to_lists(dataclasses.asdict(config))))


def _tuples_to_lists(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _tuples_to_lists(v) for k, v in value.items()}
    if isinstance(value, (tuple, list)):
        return [_tuples_to_lists(v) for v in value]
    return value


def _as_dict(cfg: DictConfig | Mapping[str, Any]) -> dict[str, Any]:
    if isinstance(cfg, DictConfig):
        return OmegaConf.to_container(cfg, resolve=True)
    return {k: (dict(v) if isinstance(v, Mapping) else v) for k, v in cfg.items()}
