"""The dm_control example runs end to end (slow: real suite physics and 256-unit networks)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLE = Path(__file__).parents[2] / "examples" / "aac_dm_control.py"


@pytest.mark.slow
def test_dm_control_example_trains_and_evaluates():
    args = ["--frames", "300", "--random-frames", "200", "--eval-every", "300"]
    result = subprocess.run(
        [sys.executable, str(EXAMPLE), *args], capture_output=True, text=True, timeout=300
    )
    assert result.returncode == 0, result.stderr
    assert "frames     300  return" in result.stdout
