"""Validation shared by every configuration dataclass of the package.

Each config (task, randomisation, algorithms, run) checks itself on construction so that bad
input fails before any model is compiled or network built, with one message format naming the
field and its allowed range. ``from_mapping`` is the one way configs are built from Hydra/YAML.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable, Mapping
from typing import Any, TypeVar

T = TypeVar("T")


def is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def is_int(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def check_range(
    name: str,
    value: Any,
    low: float,
    high: float = math.inf,
    *,
    low_open: bool = False,
    high_open: bool = False,
    hint: str = "",
) -> None:
    """Raise ``ValueError`` naming ``name`` and its interval unless ``value`` lies in it.

    The value must be finite even where the interval is not: an infinite friction, rate or
    bound would poison the simulation or the optimisation.
    """
    ok = is_number(value) and math.isfinite(value)
    ok = ok and (value > low if low_open else value >= low)
    ok = ok and (value < high if high_open else value <= high)
    if not ok:
        interval = f"{'(' if low_open else '['}{low:g}, {high:g}{')' if high_open else ']'}"
        raise ValueError(f"{name}={value!r} is outside its allowed range {interval}{hint}")


def check_vector(name: str, value: Any, length: int, low: float, high: float = math.inf, *,
                 low_open: bool = False, high_open: bool = False, hint: str = "") -> tuple:
    """A tuple of ``length`` numbers, each in the interval (named ``name[i]`` when not)."""
    if not isinstance(value, tuple) or len(value) != length:
        raise ValueError(f"{name}={value!r} is invalid; allowed: {length} numbers")
    for i, v in enumerate(value):
        check_range(f"{name}[{i}]", v, low, high, low_open=low_open, high_open=high_open,
                    hint=hint)
    return value


def check_int(name: str, value: Any, minimum: int) -> None:
    if not is_int(value) or value < minimum:
        raise ValueError(f"{name}={value!r} is invalid; allowed: an int >= {minimum}")


def check_choice(name: str, value: Any, choices: Iterable[Any]) -> None:
    choices = tuple(choices)
    if value not in choices:
        raise ValueError(f"{name}={value!r} is invalid; allowed: one of {choices}")


def check_layer_sizes(name: str, sizes: Any) -> None:
    if not isinstance(sizes, tuple) or not sizes or not all(is_int(s) and s >= 1 for s in sizes):
        raise ValueError(f"{name}={sizes!r} is invalid; allowed: a non-empty list of ints >= 1")


def check_scales(name: str, scales: Any) -> None:
    """A (possibly empty) tuple of finite numbers > 0, e.g. per-entry observation scales."""
    if not isinstance(scales, tuple) or not all(
        is_number(s) and math.isfinite(s) and s > 0 for s in scales
    ):
        raise ValueError(f"{name}={scales!r} is invalid; allowed: a list of finite numbers > 0")


def from_mapping(cls: type[T], mapping: Mapping[str, Any]) -> T:
    """Build the dataclass ``cls`` from a mapping, rejecting keys that are not its fields.

    Hydra and YAML deliver sequences as lists; the configs hold tuples (hashable, immutable).
    """
    names = sorted(f.name for f in dataclasses.fields(cls))  # type: ignore[arg-type]
    unknown = sorted(set(mapping) - set(names))
    if unknown:
        raise ValueError(f"unknown {cls.__name__} key(s) {unknown}; valid keys are {names}")
    return cls(**{k: tuple(v) if isinstance(v, list) else v for k, v in mapping.items()})
