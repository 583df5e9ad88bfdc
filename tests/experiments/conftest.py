import json

import numpy as np
import pytest

from aac_rl.experiments.grid import expand
from aac_rl.experiments.manifest import write_manifest
from aac_rl.experiments.spec import SuiteSpec


@pytest.fixture
def small_spec():
    return SuiteSpec.from_dict({
        "name": "synthetic",
        "algorithms": {"td3": ["algo=td3"], "aac_k2": ["algo=aac", "algo.num_snapshots=2"]},
        "tasks": ["single"],
        "settings": ["f05_c1", "f10_c1"],
        "seeds": [0, 1, 2],
        "frames": 1000,
        "transfer_frames": 500,
        "transfers": [{"name": "to_dual", "source": {"task": "single", "setting": "f05_c1"},
                       "target": {"task": "dual", "setting": "f05_c1"}}],
    })


@pytest.fixture
def synthetic_suite(tmp_path, small_spec):
    """A suite folder as `aac-rl suite` leaves it, with made-up evaluations: every run's
    success rate climbs linearly to its seed-dependent final value; train/td3 seed 2 is
    still running (three evaluations only), and aac_k2's tests have not run yet."""
    write_manifest(small_spec, tmp_path)
    for job in expand(small_spec):
        run = tmp_path / job.id
        run.mkdir(parents=True)
        final = 0.5 + 0.2 * job.seed
        if job.kind == "test":
            if job.algorithm == "td3":
                (run / "evaluation.json").write_text(json.dumps(
                    {"eval/success_rate": final / 2, "eval/mean_return": -1.0}))
            continue
        evaluations = job.frames // 100
        if (job.kind, job.algorithm, job.seed) == ("train", "td3", 2):
            evaluations = 3
        else:
            (run / "summary.json").write_text("{}")
        with open(run / "metrics.jsonl", "w") as file:
            for i in range(1, evaluations + 1):
                success = final * i / (job.frames // 100)
                file.write(json.dumps({"frames": 100 * i, "eval/success_rate": success,
                                       "eval/mean_return": float(np.log(success)),
                                       "time/eval_s": 0.1}) + "\n")
    return tmp_path
