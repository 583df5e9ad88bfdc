"""A suite folder with made-up evaluations, for the report's and the claims' tests."""

import json

import numpy as np

from aac_rl.experiments.grid import expand
from aac_rl.experiments.manifest import write_manifest


def write_synthetic_suite(spec, folder):
    """The folder `aac-rl suite` would leave for ``spec``: every run's success rate climbs
    linearly to its seed-dependent final value; train/td3 seed 2 is still running (three
    evaluations only), and aac_k2's tests have not run yet."""
    write_manifest(spec, folder)
    for job in expand(spec):
        run = folder / job.id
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
    return folder
