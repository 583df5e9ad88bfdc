"""Every hyperparameter of adInfoHRL, defaulting to the paper (Osa, Tangkaratt & Sugiyama, ICLR
2019) and its official code (``TakaOsa/adInfoHRL``).

One typed dataclass so that the Hydra ``algo`` group, the trainer and the tests share a single
source of truth; it validates itself on construction so that a bad value fails before any
network is built or any frame collected. :meth:`AdInfoHRLConfig.authors_code` gives the
variant that the official code ran (docs/hrl.md, "Running it as the official code ran").
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any, ClassVar, Literal, get_args

from aac_rl.validation import (
    check_choice,
    check_int,
    check_layer_sizes,
    check_range,
    check_scales,
    from_mapping,
)

Objective = Literal["paper", "authors_code"]
OBJECTIVES: tuple[str, ...] = get_args(Objective)
ImportanceWeights = Literal["advantage", "inverse_density"]
IMPORTANCE_WEIGHTS: tuple[str, ...] = get_args(ImportanceWeights)
OFFICIAL_LAST_LAYER_INIT = 3e-3
"""The official code draws every final layer's kernel from U(±3e-3) (Keras ``RandomUniform``)."""
_HIDDEN_SIZES_FIELDS: tuple[str, ...] = ("hidden_sizes", "option_hidden_sizes")
_TUPLE_FIELDS: tuple[str, ...] = (*_HIDDEN_SIZES_FIELDS, "observation_scale")
_LAST_LAYER_INIT_FIELDS: tuple[str, ...] = (
    "actor_last_layer_init",
    "critic_last_layer_init",
    "option_last_layer_init",
)
_POSITIVE_INT_FIELDS: tuple[str, ...] = (
    "batch_size",
    "policy_delay",
    "option_hold_steps",
    "option_update_every",
    "option_update_iters",
    "option_batch_size",
)
_NON_NEGATIVE_FLOAT_FIELDS: tuple[str, ...] = (
    "exploration_noise",
    "policy_noise",
    "noise_clip",
    "info_coef",
    "c_ent",
    "c_reg",
    "perturbation",
)


@dataclass
class AdInfoHRLConfig:
    """adInfoHRL (Osa, Tangkaratt & Sugiyama, ICLR 2019) on top of TD3."""

    trains_populations: ClassVar[bool] = False
    """One seed per process: its option actor carries an option and a hold counter between
    steps and is not stacked over runs."""

    algo: Literal["adinfohrl"] = "adinfohrl"
    """Fixed tag read by the trainer's ``algo`` config group."""

    num_options: int = 4
    """Number O of option policies (the paper compares 2, 4 and 6)."""
    hidden_sizes: tuple[int, ...] = (400, 300)
    """Hidden widths of each option policy and of each of the two critics shared by all options
    (the same key as the actor-critic agents' config)."""
    option_hidden_sizes: tuple[int, ...] = (400, 300)
    """Encoder widths of the option network p(o|s,a); the decoder mirrors them."""

    actor_lr: float = 1e-3
    critic_lr: float = 1e-3
    option_lr: float = 1e-3
    batch_size: int = 100
    """Replay minibatch of one critic step (and of the option-policy step, unless
    ``policy_batch_size`` is set)."""
    policy_batch_size: int | None = None
    """Replay minibatch of one option-policy step. ``None``: the critic's minibatch of the same
    update; an int: a separate uniform draw of that many samples, independent of the critic's
    (the official code: 400, i.e. ~100 samples per option at O = 4 instead of ~25). The trainer
    then draws :attr:`replay_sample_size` rows per update and the agent splits them."""
    gamma: float = 0.99
    tau: float = 0.005
    """Polyak rate of the target option policies and target critics."""

    exploration_noise: float = 0.2
    """Std of the Gaussian noise added to the acting option's action during collection."""
    policy_noise: float = 0.2
    """Std of TD3's target-policy smoothing noise."""
    noise_clip: float = 0.5
    """Clip of the target smoothing noise (the official code uses 0.5)."""
    policy_delay: int = 2
    """Critic steps per option-policy step and target update."""
    option_hold_steps: int = 3
    """Environment steps an option is held before the gating re-selects one."""
    init_random_frames: int = 10_000
    """Frames collected with uniformly random actions before the policy acts."""
    learning_starts: int | None = None
    """Frames collected before the first update of the critic and option policies and the first
    option-network training (then trained again every ``option_update_every`` frames).
    ``None``: ``init_random_frames``, learning starts when the policy starts acting; the
    official code: 1000, learning on random actions until ``init_random_frames``. At most
    ``init_random_frames``."""

    option_update_every: int = 5000
    """Frames between two option-network trainings (and the size of its on-policy buffer)."""
    option_update_iters: int = 4000
    """Gradient steps of one option-network training."""
    option_batch_size: int = 50
    """Minibatch of one option-network gradient step."""
    info_coef: float = 0.1
    """λ: weight of the advantage-weighted information term."""
    c_ent: float = 4.0
    """Weight of the marginal option entropy inside the information term."""
    c_reg: float = 1.0
    """Weight of the perturbation-consistency KL term."""
    perturbation: float = 0.04
    """Relative scale ε of the input perturbation: x + ε·|x|·N(0, 1)."""
    observation_scale: tuple[float, ...] = ()
    """Fixed per-entry divisors of the observation before any network sees it (as for the
    actor-critic agents, :mod:`aac_rl.agents.observation`); empty: the env's units."""
    actor_last_layer_init: float | None = None
    """Draw each option policy's output layer from U(-w, w) (DDPG: 3e-3; 0: exactly zero
    actions before training); ``None``: PyTorch's default."""
    critic_last_layer_init: float | None = None
    """The same for the output layer of both critics (the official code: 3e-3)."""
    option_last_layer_init: float | None = None
    """The same for the option network's two output layers, the encoder's logits and the
    decoder's reconstruction (the official code: 3e-3)."""
    objective: Objective = "paper"
    """``"paper"`` maximises the weighted mutual information (batch means throughout);
    ``"authors_code"`` reproduces the official code as written (opposite sign of the
    information term, batch sums for the conditional entropy and the KL term)."""
    importance_weights: ImportanceWeights = "advantage"
    """Weights of the option network's information term, normalised to mean 1.
    ``"advantage"``: exp(A - max A) / p_behaviour (the paper); ``"inverse_density"``:
    1 / p_behaviour, what the official code computed: its ``exp(A - np.max(A))`` applies numpy's
    max to a symbolic TensorFlow 1 tensor, which returns that tensor, so the exponent is 0
    (docs/hrl.md gives the evidence)."""

    def __post_init__(self) -> None:
        for name in _TUPLE_FIELDS:  # lists from YAML / Hydra become tuples
            value = getattr(self, name)
            if isinstance(value, Iterable) and not isinstance(value, str):
                setattr(self, name, tuple(value))
        self.validate()

    def validate(self) -> None:
        """Raise ``ValueError`` naming the first field outside its allowed range."""
        check_choice("algo", self.algo, ("adinfohrl",))
        check_choice("objective", self.objective, OBJECTIVES)
        check_choice("importance_weights", self.importance_weights, IMPORTANCE_WEIGHTS)
        check_int("num_options", self.num_options, minimum=2)
        for name in _POSITIVE_INT_FIELDS:
            check_int(name, getattr(self, name), minimum=1)
        check_int("init_random_frames", self.init_random_frames, minimum=0)
        if self.policy_batch_size is not None:
            check_int("policy_batch_size", self.policy_batch_size, minimum=1)
        if self.learning_starts is not None:
            check_int("learning_starts", self.learning_starts, minimum=0)
            if self.learning_starts > self.init_random_frames:
                raise ValueError(
                    f"learning_starts={self.learning_starts!r} is invalid; allowed: an int in "
                    f"[0, init_random_frames={self.init_random_frames}] (None: learn from "
                    "init_random_frames on)"
                )
        for name in _HIDDEN_SIZES_FIELDS:
            check_layer_sizes(name, getattr(self, name))
        for name in ("actor_lr", "critic_lr", "option_lr"):
            check_range(name, getattr(self, name), 0.0, low_open=True)
        check_range("gamma", self.gamma, 0.0, 1.0)
        check_range("tau", self.tau, 0.0, 1.0, low_open=True)
        for name in _NON_NEGATIVE_FLOAT_FIELDS:
            check_range(name, getattr(self, name), 0.0)
        check_scales("observation_scale", self.observation_scale)
        for name in _LAST_LAYER_INIT_FIELDS:
            if getattr(self, name) is not None:
                check_range(name, getattr(self, name), 0.0, 1.0)

    @property
    def replay_sample_size(self) -> int:
        """Rows of one replay sample handed to ``update``: the critic's ``batch_size``, then
        the option policies' separate ``policy_batch_size`` (if set)."""
        return self.batch_size + (self.policy_batch_size or 0)

    @property
    def first_update_frame(self) -> int:
        """Frames collected before learning starts (``learning_starts``, by default
        ``init_random_frames``)."""
        return self.init_random_frames if self.learning_starts is None else self.learning_starts

    @classmethod
    def authors_code(cls, **overrides: Any) -> AdInfoHRLConfig:
        """adInfoHRL as the official code (``TakaOsa/adInfoHRL``, ``adInfoHRL.py`` and
        ``adInfoHRL_agent.py``) ran it: its loss as written, 1/p importance weights, a separate
        option-policy minibatch of 400, learning from frame 1000 (random actions up to 1e4)
        and every final layer drawn from U(±3e-3). Any field can still be overridden (e.g.
        ``num_options=6``)."""
        settings = dict(
            objective="authors_code",
            importance_weights="inverse_density",
            policy_batch_size=400,
            learning_starts=1000,
            init_random_frames=10_000,
            actor_last_layer_init=OFFICIAL_LAST_LAYER_INIT,
            critic_last_layer_init=OFFICIAL_LAST_LAYER_INIT,
            option_last_layer_init=OFFICIAL_LAST_LAYER_INIT,
        )
        return cls(**{**settings, **overrides})

    @classmethod
    def from_dict(cls, mapping: Mapping[str, Any]) -> AdInfoHRLConfig:
        """Build from a plain mapping (e.g. a Hydra config); unknown keys are an error."""
        return from_mapping(cls, mapping)

    def to_dict(self) -> dict[str, Any]:
        """The init fields as a plain dict (round-trips through ``from_dict``)."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}

