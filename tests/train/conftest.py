import pytest

# A run small enough for a test: a short episode, tiny networks, few frames.
TINY = [
    "env.episode_steps=40",  # the residual controller inserts in ~30 steps
    "algo.hidden_sizes=[32,32]",
    "algo.batch_size=32",
    "algo.init_random_frames=50",
    "total_frames=200",
    "frames_per_batch=10",
    "checkpoint_every=100",
    "eval_every=100",
    "eval_episodes=2",
    "progress=false",
    "logger=none",
]


@pytest.fixture
def tiny_overrides(tmp_path):
    def overrides(*extra: str, run: str = "run") -> list[str]:
        return [*TINY, f"output_dir={tmp_path / run}", *extra]

    return overrides
