"""The local backend's worker processes end with the suite's process."""

import os
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

DRIVER = textwrap.dedent("""
    import os, time
    from aac_rl.experiments.backends import worker_pool

    pool = worker_pool(1)
    print(pool.submit(os.getpid).result(), flush=True)
    pool.submit(time.sleep, 300)  # a worker busy with a long run
    time.sleep(300)
""")


def running(pid: int) -> bool:
    """Whether ``pid`` is a live process; an exited one that its new parent has not reaped yet
    (a zombie) is not."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except FileNotFoundError:
        return not Path("/proc").is_dir()  # reaped meanwhile, or no /proc to tell (macOS)


@pytest.mark.skipif(sys.platform == "win32", reason="an orphan keeps its parent id on Windows")
def test_a_busy_worker_exits_when_its_suite_is_killed():
    driver = subprocess.Popen([sys.executable, "-c", DRIVER], stdout=subprocess.PIPE, text=True)
    worker = int(driver.stdout.readline())
    try:
        driver.kill()  # SIGKILL: the suite's process runs no shutdown of its pool
        driver.wait()
        deadline = time.monotonic() + 30
        while running(worker) and time.monotonic() < deadline:
            time.sleep(0.2)
        assert not running(worker), "the worker trained on after its suite was killed"
    finally:
        if running(worker):
            os.kill(worker, 9)
