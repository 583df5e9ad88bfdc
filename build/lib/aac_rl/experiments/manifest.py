"""``suite.json``: the spec a suite folder was run with, the contract between suite and plot.

It holds the validated spec only; the runs, their folders and how they group into figures follow
from it through :func:`aac_rl.experiments.grid.expand`, so ``aac-rl plot`` never has to guess
what a folder name means.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

from aac_rl.experiments.spec import SuiteSpec

MANIFEST_NAME = "suite.json"


def write_manifest(spec: SuiteSpec, suite_dir: Path) -> Path:
    suite_dir.mkdir(parents=True, exist_ok=True)
    path = suite_dir / MANIFEST_NAME
    path.write_text(json.dumps(dataclasses.asdict(spec), indent=2))
    return path


def read_manifest(suite_dir: Path) -> SuiteSpec:
    path = Path(suite_dir) / MANIFEST_NAME
    if not path.is_file():
        raise FileNotFoundError(f"{path} not found: is {suite_dir} the output_dir of an "
                                "`aac-rl suite` run?")
    return SuiteSpec.from_dict(json.loads(path.read_text()))
