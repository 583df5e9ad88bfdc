"""AACLoss as a drop-in for TD3Loss, each group of checks in a fresh interpreter.

The checks live in ``td3_conformance_checks.py``; each group below runs them in a new Python
process, because what a loss class supports can depend on what the process has built before
(issue 14: ``select_out_keys`` and the keyword call failed on AACLoss until some TD3Loss had
been instantiated, which an in-process test that builds TD3Loss first cannot see). The first
group is that regression: its first checks assert that no TD3Loss exists yet. Three
processes keep the module at a few seconds of CPU each (most of it importing torch).
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
import td3_conformance_checks

CHECKS_SCRIPT = Path(td3_conformance_checks.__file__)
REPO_ROOT = CHECKS_SCRIPT.parents[2]

GROUPS = {
    # The regression of issue 14: the first three checks run before any TD3Loss exists.
    "public_api_before_any_td3loss": [
        "subclass_select_out_keys",
        "select_out_keys",
        "keyword_call",
        "selected_and_keyword_outputs_equal_td3",
    ],
    "outputs_keys_and_value_estimators": [
        "constructor_conventions",
        "reductions",
        "prioritized_weights",
        "separate_losses",
        "deactivate_vmap",
        "reset_parameters",
        "set_keys_for_every_accepted_key",
        "value_estimators",
    ],
    "state_moves_and_updater": [
        "state_dict_round_trip",
        "dtype_moves",
        "device_moves",
        "snapshot_updater_where_soft_update_is_accepted",
    ],
}


def run_in_fresh_process(checks: list[str]) -> subprocess.CompletedProcess:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(REPO_ROOT), env.get("PYTHONPATH")]))
    env.setdefault("OMP_NUM_THREADS", "1")
    return subprocess.run(
        [sys.executable, str(CHECKS_SCRIPT), *checks],
        capture_output=True,
        text=True,
        env=env,
        cwd=REPO_ROOT,
        timeout=300,
    )


@pytest.mark.parametrize("checks", list(GROUPS.values()), ids=list(GROUPS))
def test_checks_pass_in_a_fresh_process(checks):
    result = run_in_fresh_process(checks)
    assert result.returncode == 0, f"{result.stdout}\n{result.stderr}"
    assert result.stdout.split() == [word for name in checks for word in ("passed:", name)]


def test_every_check_belongs_to_a_group():
    grouped = [name for checks in GROUPS.values() for name in checks]
    assert sorted(grouped) == sorted(td3_conformance_checks.CHECKS)
