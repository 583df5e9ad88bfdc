"""The batched env: specs, member-for-member equality with ``make_env``, partial resets,
per-member randomisation, collectors, an unstable member, bad seeds."""

import gc

import numpy as np
import pytest
import torch
from torchrl.collectors import Collector
from torchrl.envs.utils import check_env_specs

from aac_rl.envs import (
    BatchedPegInHoleEnv,
    DomainRandomization,
    PegInHoleConfig,
    RandomizationConfig,
    ScriptedInsertion,
    make_batched_env,
    make_env,
)

# Short episodes that the scripted policy ends at different steps per seed (success at
# ~20-40 steps depending on the hole offset, truncation at 40), with F/T noise, so that every
# random stream the task has is in play.
CONFIG = PegInHoleConfig(episode_steps=40, ft_noise_n=0.2)
RANDOMIZATION = RandomizationConfig(friction=(0.3, 0.8), clearance_mm=(0.8, 1.5),
                                    hole_noise_mm=(0.0, 2.0), ft_noise_n=(0.0, 0.3))
SEEDS = [3, 11, 4]


def _drive(env, policy, steps):
    """``steps`` of step_and_maybe_reset (as collectors do); the stacked step outputs."""
    td = env.reset()
    outputs = []
    for _ in range(steps):
        policy(td)
        out, td = env.step_and_maybe_reset(td)
        outputs.append(out.clone())
    return torch.stack(outputs, dim=env.batch_dims)


def _replay(env, actions):
    """Replay ``actions`` [T, 6] through a single env with step_and_maybe_reset."""
    td = env.reset()
    outputs = []
    for action in actions:
        out, td = env.step_and_maybe_reset(td.set("action", action))
        outputs.append(out.clone())
    return torch.stack(outputs)


@pytest.mark.parametrize("seeds", [[0], [0, 1, 2], [[0, 1], [2, 3], [4, 5]]],
                         ids=["N=1", "N=3", "N,E=3,2"])
def test_check_env_specs_and_keys(seeds):
    env = make_batched_env(CONFIG, randomization=RANDOMIZATION, seeds=seeds)
    check_env_specs(env)
    single = make_env(CONFIG, randomization=RANDOMIZATION, seed=0)
    batch = torch.Size(np.shape(seeds))
    assert env.batch_size == batch
    for name in ("full_action_spec", "full_observation_spec", "full_reward_spec",
                 "full_done_spec"):
        assert getattr(env, name) == getattr(single, name).expand(*batch), name
    td = env.rollout(3)
    assert td.batch_size == (*batch, 3)
    assert set(td["next"].keys()) == set(single.rollout(3)["next"].keys())


def test_members_reproduce_make_env_across_partial_resets():
    """Member i is make_env(seed=SEEDS[i]): every output, for 150 steps in which the members'
    episodes end at different steps (success or truncation) and restart through the
    "_reset" mask, with the randomised dynamics drawn from each member's own stream."""
    env = make_batched_env(CONFIG, randomization=RANDOMIZATION, seeds=SEEDS)
    batched = _drive(env, ScriptedInsertion(CONFIG), steps=150)
    done = batched["next", "done"].squeeze(-1)
    # The test means something: episodes ended, at different steps for different members.
    assert (done.sum(-1) >= 3).all()
    assert len({tuple(row.nonzero().flatten().tolist()) for row in done}) == len(SEEDS)
    for i, seed in enumerate(SEEDS):
        single = make_env(CONFIG, randomization=RANDOMIZATION, seed=seed)
        expected = _replay(single, batched["action"][i])
        assert (batched[i] == expected).all(), f"member {i} (seed {seed})"


def test_randomization_differs_across_members_and_is_reproducible():
    def dr_params(seeds):
        env = make_batched_env(CONFIG, randomization=RANDOMIZATION, seeds=seeds)
        assert isinstance(env.transform[-1], DomainRandomization)
        return _drive(env, ScriptedInsertion(CONFIG), steps=100)["next", "dr_params"]

    first = dr_params([5, 6, 7, 8])
    assert torch.equal(first, dr_params([5, 6, 7, 8]))
    # Members draw different dynamics (friction, clearance, hole offsets, noise level)...
    initial = first[:, 0]
    assert (initial[:, None] != initial[None, :]).all(-1).sum() == 4 * 3
    # ...and new dynamics per episode: each member's row changes at its own resets.
    assert all(len(torch.unique(member[:, 0])) >= 2 for member in first)
    # A member's draws depend on its seed only, not on its neighbours.
    assert torch.equal(dr_params([9, 6])[1], first[1])


def test_physics_follows_each_members_draws():
    env = make_batched_env(CONFIG, randomization=RANDOMIZATION, seeds=[1, 2])
    td = env.reset()
    frictions = []
    for member, dr in zip(env.base_env.members, td["dr_params"]):
        model = member.physics.model
        contact = model.geom_contype + model.geom_conaffinity > 0
        frictions.append(model.geom_friction[contact, 0])
        np.testing.assert_allclose(frictions[-1], float(dr[0]), rtol=1e-6)
    assert frictions[0][0] != frictions[1][0]


def test_collector_keeps_each_members_episodes():
    """A Collector over the batched env collects, for member i, what a Collector over
    make_env(seed=SEEDS[i]) collects (episode boundaries and trajectory ids per member)."""
    policy = ScriptedInsertion(CONFIG)
    frames = 60
    collector = Collector(make_batched_env(CONFIG, randomization=RANDOMIZATION, seeds=SEEDS),
                          policy, frames_per_batch=len(SEEDS) * frames // 2,
                          total_frames=len(SEEDS) * frames, auto_register_policy_transforms=True)
    batched = torch.cat(list(collector), dim=1)
    collector.shutdown()
    assert batched.batch_size == (len(SEEDS), frames)
    for i, seed in enumerate(SEEDS):
        single = Collector(make_env(CONFIG, randomization=RANDOMIZATION, seed=seed), policy,
                           frames_per_batch=frames, total_frames=frames,
                           auto_register_policy_transforms=True)
        expected = next(iter(single))
        single.shutdown()
        member = batched[i]
        assert member["next", "done"].sum() >= 1
        for key in (("next", "observation"), ("next", "reward"), ("next", "done"), "action",
                    ("next", "dr_params")):
            assert torch.equal(member[key], expected[key]), (i, key)
        # Trajectory ids restart per member episode, as in the single env.
        ids = member["collector", "traj_ids"]
        assert torch.equal(ids.diff() != 0, expected["collector", "traj_ids"].diff() != 0)


def _run_with_nan_at_step_1(env, members):
    """7 zero-action steps (step_and_maybe_reset); before step 1, the velocity of
    ``members`` becomes NaN."""
    td = env.reset()
    zero = torch.zeros(*env.batch_size, 6)
    outputs = []
    for t in range(7):
        if t == 1:
            for member in members:
                member.physics.data.qvel[0] = np.nan
        out, td = env.step_and_maybe_reset(td.set("action", zero))
        outputs.append(out.clone())
    return torch.stack(outputs, dim=env.batch_dims)


def test_an_unstable_member_ends_its_episode_and_the_others_go_on():
    env = make_batched_env(CONFIG, seeds=SEEDS)
    batched = _run_with_nan_at_step_1(env, [env.base_env.members[1]])
    step = batched[:, 1]["next"]
    assert step["unstable"].squeeze(-1).tolist() == [False, True, False]
    assert step["done"].squeeze(-1).tolist() == [False, True, False]
    assert step["terminated"][1] and step["reward"][1].item() == 0.0
    assert torch.isfinite(batched["next", "observation"]).all()
    assert batched["next", "done"].sum() == 1  # nobody else stopped, member 1 restarted clean
    # Each member, the unstable one included, is its single env under the same events.
    for i, seed in enumerate(SEEDS):
        single = make_env(CONFIG, seed=seed)
        broken = [single.base_env.composer_env] if i == 1 else []
        assert (batched[i] == _run_with_nan_at_step_1(single, broken)).all(), i


def test_partial_steps_leave_finished_members_alone():
    """rollout(break_when_all_done=True) steps only the members still running: a member's
    episode is the single env's episode, however long the others run."""
    env = make_batched_env(CONFIG, randomization=RANDOMIZATION, seeds=SEEDS)
    rollout = env.rollout(CONFIG.episode_steps, ScriptedInsertion(CONFIG),
                          break_when_any_done=False, break_when_all_done=True)
    lengths = []
    for i, seed in enumerate(SEEDS):
        single = make_env(CONFIG, randomization=RANDOMIZATION, seed=seed).rollout(
            CONFIG.episode_steps, ScriptedInsertion(CONFIG))
        n = single.shape[0]
        lengths.append(n)
        assert torch.equal(rollout[i, :n]["next", "observation"], single["next", "observation"])
        assert rollout[i, n - 1]["next", "done"] and not rollout[i, : n - 1]["next", "done"].any()
    assert len(set(lengths)) > 1


def test_set_seed_and_set_member_seeds():
    policy = ScriptedInsertion(CONFIG)
    env = make_batched_env(CONFIG, randomization=RANDOMIZATION, seeds=[[0, 0], [0, 0]])
    env.set_seed(20)  # member i (row-major) gets 20 + i
    via_set_seed = env.rollout(4, policy)["next", "observation"]
    env.base_env.set_member_seeds([[20, 21], [22, 23]])
    assert torch.equal(env.rollout(4, policy)["next", "observation"], via_set_seed)
    single = make_env(CONFIG, randomization=RANDOMIZATION, seed=23).rollout(4, policy)
    assert torch.equal(via_set_seed[1, 1], single["next", "observation"])
    with pytest.raises(ValueError, match="batch shape"):
        env.base_env.set_member_seeds([1, 2, 3, 4])


def test_members_outlive_the_spec_wrapper_and_close_once():
    gc.disable()  # so that the wrapper the specs were read from is collected at a known time
    try:
        env = make_batched_env(CONFIG, seeds=[0, 1])
        env.rollout(2)  # composer compiles the physics at the first reset
        models = [member.physics.model.ptr for member in env.base_env.members]
    finally:
        gc.enable()
    gc.collect()  # deleting that wrapper must not close member 0
    env.rollout(2)
    assert all(member.physics.model.ptr is model
               for member, model in zip(env.base_env.members, models))
    env.close()
    env.close()  # a second close (e.g. from __del__) is harmless
    assert env.is_closed


@pytest.mark.parametrize("seeds, match", [
    ([], "non-empty"), (3, "non-empty"), ([1.5, 2.0], "integers"), ([True], "integers"),
    ([-1, 2], r"\[0, 4294967295\]"), ([2**32], r"\[0, 4294967295\]"),
    ([[1, 2], [3]], "rectangular"),
])
def test_bad_seeds_raise_before_anything_is_built(seeds, match):
    with pytest.raises(ValueError, match=match):
        BatchedPegInHoleEnv(CONFIG, seeds=seeds)


def test_a_non_finite_action_raises_before_any_member_steps():
    env = make_batched_env(CONFIG, seeds=[[0, 1], [2, 3]])
    td = env.reset()
    action = torch.zeros(2, 2, 6)
    action[1, 0, 2] = float("nan")
    with pytest.raises(ValueError, match=r"member \(1, 0\) got"):
        env.step(td.set("action", action))
    # No member moved: the next step is the first step of an untouched batch.
    zero = torch.zeros(2, 2, 6)
    untouched = make_batched_env(CONFIG, seeds=[[0, 1], [2, 3]])
    expected = untouched.step(untouched.reset().set("action", zero))["next"]
    assert (env.step(td.set("action", zero))["next"] == expected).all()


def test_bad_randomization_raises_before_anything_is_built():
    with pytest.raises(ValueError, match="randomization.clearance_mm"):
        make_batched_env(CONFIG, randomization=RandomizationConfig(clearance_mm=40.0),
                         seeds=[0, 1])
