"""The ``aac-rl suite`` and ``aac-rl plot`` commands (registered in :mod:`aac_rl.cli`).

Both compose their configs with Hydra like ``aac-rl train`` (``configs/suite.yaml`` with an
``experiment`` preset, ``configs/plot.yaml``), so ``--cfg`` prints what would run. Heavy imports
wait until a command runs: ``aac-rl --help`` stays fast.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

from omegaconf import DictConfig, OmegaConf

if TYPE_CHECKING:
    from aac_rl.experiments.spec import SuiteSpec


def suite_command(overrides: Sequence[str], *, print_only: bool = False) -> int:
    """Run a grid of runs: aac-rl suite experiment=paper_curves jobs=2 (skips finished runs)"""
    from aac_rl.experiments.runner import run_suite
    from aac_rl.experiments.spec import SuiteConfig, SuiteSpec

    cfg = _compose("suite", overrides)
    if print_only:
        print(OmegaConf.to_yaml(cfg, resolve=True))
        return 0
    data = OmegaConf.to_container(cfg, resolve=True)
    spec = _selected(SuiteSpec.from_dict(data.pop("experiment")), data.pop("algorithms"))
    try:
        result = run_suite(spec, SuiteConfig(**data))
    except ImportError as error:  # backend=ray without Ray installed
        raise ValueError(str(error)) from error
    return 1 if result.failed else 0


def plot_command(overrides: Sequence[str], *, print_only: bool = False) -> int:
    """Figures and results table of a suite: aac-rl plot suite_dir=suites/paper_curves"""
    from aac_rl.experiments.manifest import read_manifest
    from aac_rl.experiments.report import ReportConfig, make_report
    from aac_rl.experiments.spec import SuiteSpec

    cfg = _compose("plot", overrides)
    if print_only:
        print(OmegaConf.to_yaml(cfg, resolve=True))
        return 0
    data = OmegaConf.to_container(cfg, resolve=True)
    experiment, algorithms = data.pop("experiment", None), data.pop("algorithms")
    config = ReportConfig.from_dict(data)
    spec = SuiteSpec.from_dict(experiment) if experiment else read_manifest(config.suite_dir)
    for path in make_report(config, spec=_selected(spec, algorithms)):
        print(path)
    return 0


def _selected(spec: SuiteSpec, algorithms: list[str] | None) -> SuiteSpec:
    """The command's ``algorithms=[...]``: the preset's algorithms to run or report (null: all)."""
    return spec if algorithms is None else spec.select(algorithms)


def _compose(name: str, overrides: Sequence[str]) -> DictConfig:
    from aac_rl.train.config import load_config

    cfg = load_config(name, overrides)
    missing = sorted(OmegaConf.missing_keys(cfg))
    if missing:
        raise ValueError(f"missing value for {missing}: give it as key=value")
    return cfg
