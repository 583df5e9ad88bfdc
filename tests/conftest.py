"""Settings every test process needs before any test module imports its libraries, and the
fixtures shared across test folders."""

import contextlib
import os

import pytest

# The local Ray runtime of the suite tests talks to nothing but this machine's loopback. By
# default Ray advertises (and connects to) the machine's outward address even for a one-machine
# runtime; this flag, read when ray is first imported, makes it use 127.0.0.1. Usage statistics
# off: Ray would report them. (The cloud-metadata probe of Ray's dashboard is handled by the Ray
# suite test itself, tests/experiments/test_suite.py.)
os.environ.setdefault("RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER", "0")
os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")


@pytest.fixture
def killed_at_evaluation(monkeypatch):
    """``with killed_at_evaluation(n): ...`` — the trainer stops with ``KeyboardInterrupt`` at
    its ``n``-th evaluation (as a kill would stop it: no checkpoint after the last one)."""
    import aac_rl.train.trainer as trainer

    @contextlib.contextmanager
    def killed(n: int):
        real_evaluate, calls = trainer.evaluate_batched, []

        def evaluate_then_die(*args, **kwargs):
            calls.append(1)
            if len(calls) == n:
                raise KeyboardInterrupt
            return real_evaluate(*args, **kwargs)

        monkeypatch.setattr(trainer, "evaluate_batched", evaluate_then_die)
        try:
            with pytest.raises(KeyboardInterrupt):
                yield
        finally:
            monkeypatch.setattr(trainer, "evaluate_batched", real_evaluate)

    return killed
