"""``aac-rl``: the command line of the package.

    aac-rl demo     [env overrides] [episodes=N] [video=PATH] [camera=NAME]   scripted baseline
    aac-rl plot-ft  [path=PNG]                                   paper Fig. 2 (F/T traces)
    aac-rl train    [overrides]                                  one training run (Hydra config)
    aac-rl evaluate checkpoint=RUN [overrides]                   test a trained policy
    aac-rl suite    [experiment=PRESET] [jobs=N]                 a grid of runs (resumable)
    aac-rl plot     suite_dir=DIR                                figures + results table

Overrides use Hydra's ``key=value`` syntax against ``configs/``; ``aac-rl train --cfg`` prints
the composed configuration without running anything.
"""

from __future__ import annotations

import argparse
import json
import logging
import sys
import warnings
from collections.abc import Sequence
from pathlib import Path

from omegaconf import OmegaConf

from aac_rl.experiments.commands import plot_command, suite_command


def main(argv: Sequence[str] | None = None) -> int:
    # torchrl 0.15 announces, at import time, deprecations of classes it defines itself; and
    # dm_control.composer turns every DeprecationWarning to "always" when imported: silence the
    # former after the latter, before torchrl is imported.
    import dm_control.composer  # noqa: F401

    warnings.filterwarnings(
        "ignore", message="Creating .*WeightUpdater", category=DeprecationWarning
    )
    from hydra.errors import HydraException

    logging.getLogger("torchrl").setLevel(logging.WARNING)  # not one INFO line per buffer

    parser = argparse.ArgumentParser(prog="aac-rl", description=__doc__.split("\n\n")[0])
    commands = parser.add_subparsers(dest="command", required=True)
    for name, handler in COMMANDS.items():
        sub = commands.add_parser(name, help=handler.__doc__.splitlines()[0])
        sub.add_argument("--cfg", action="store_true", help="print the composed config and exit")
        sub.add_argument("overrides", nargs="*", help="Hydra overrides, key=value")
        sub.set_defaults(handler=handler)
    args = parser.parse_args(argv)
    try:
        return args.handler(args.overrides, print_only=args.cfg)
    except (ValueError, FileNotFoundError, HydraException) as error:
        print(f"aac-rl {args.command}: error: {error}", file=sys.stderr)
        return 2


def train_command(overrides: Sequence[str], *, print_only: bool = False) -> int:
    """Train one agent: aac-rl train algo=aac env=single seed=0 ..."""
    from aac_rl.train.config import Experiment
    from aac_rl.train.trainer import train

    cfg = _compose_train_config(overrides)
    if print_only:
        print(OmegaConf.to_yaml(cfg, resolve=True))
        return 0
    experiment = Experiment.from_config(cfg)  # validates every key before any work starts
    summary = train(experiment, resume=cfg.resume is not None)
    print(json.dumps(summary, indent=2))
    return 0


def evaluate_command(overrides: Sequence[str], *, print_only: bool = False) -> int:
    """Test a trained policy: aac-rl evaluate checkpoint=RUN env=dual episodes=20 video=true"""
    from aac_rl.train.config import load_config
    from aac_rl.train.evaluate_checkpoint import evaluate_checkpoint

    cfg = load_config("evaluate", overrides)
    if print_only:
        print(OmegaConf.to_yaml(cfg, resolve=True))
        return 0
    groups = {o.split("=")[0].lstrip("+~").split(".")[0] for o in overrides}
    env_given = bool(groups & {"env", "setting"})
    result = evaluate_checkpoint(cfg, use_run_env=not env_given)
    print(json.dumps(result, indent=2))
    return 0


def demo_command(overrides: Sequence[str], *, print_only: bool = False) -> int:
    """Scripted search-and-insert baseline: success rate, plus a video of the first episode."""
    from aac_rl.envs import PegInHoleConfig
    from aac_rl.envs.demo import run_scripted_demo
    from aac_rl.train.config import load_config

    cfg = load_config("demo", overrides)
    if print_only:
        print(OmegaConf.to_yaml(cfg, resolve=True))
        return 0
    env = OmegaConf.to_container(cfg.env, resolve=True)
    env.pop("randomization")
    result = run_scripted_demo(
        PegInHoleConfig.from_dict(env),
        episodes=cfg.episodes,
        seed=cfg.seed,
        video_path=cfg.video,
        camera=cfg.camera,
    )
    print(json.dumps(result, indent=2))
    return 0


def plot_ft_command(overrides: Sequence[str], *, print_only: bool = False) -> int:
    """Paper Fig. 2: F/T traces of the scripted PD insertion at several clearances/frictions."""
    from aac_rl.envs.demo import plot_ft_traces

    options = dict(o.split("=", 1) for o in overrides)
    path = Path(options.pop("path", "ft_traces.png"))
    if options:
        raise ValueError(f"unknown option(s) {sorted(options)}; valid: ['path']")
    if not print_only:
        print(plot_ft_traces(str(path)))
    return 0


def _compose_train_config(overrides: Sequence[str]):
    """``resume=RUN_DIR`` continues from that run's saved config (other overrides apply on top)."""
    from aac_rl.train.config import load_config

    cfg = load_config("train", overrides)
    if cfg.resume is not None:
        saved = Path(cfg.resume) / "config.yaml"
        if not saved.is_file():
            raise FileNotFoundError(f"resume={cfg.resume}: no config.yaml in that run folder")
        cfg = OmegaConf.merge(OmegaConf.load(saved), OmegaConf.from_dotlist(list(overrides)))
        cfg.output_dir = str(Path(cfg.resume))
    return cfg


COMMANDS = {
    "demo": demo_command,
    "plot-ft": plot_ft_command,
    "train": train_command,
    "evaluate": evaluate_command,
    "suite": suite_command,
    "plot": plot_command,
}

if __name__ == "__main__":
    raise SystemExit(main())
