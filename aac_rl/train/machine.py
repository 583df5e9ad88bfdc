"""Which machine trained a run, kept in its ``summary.json``.

Two machines with the same code, pins and seeds can train the same run to different numbers
(docs/RESULTS.md measures one case), most likely because the CPU kernels torch picks (AVX2,
AVX-512, ...) round a network's products differently and a contact-rich episode amplifies a
last-bit difference into another trajectory. A curve is then reproducible bit for bit only
on a machine like the one that made it, so the run says which one that was.
"""

from __future__ import annotations

import platform
from importlib import metadata
from pathlib import Path

import torch

PACKAGES = ("torch", "torchrl", "tensordict", "mujoco", "dm-control", "numpy")


def cpu_model() -> str:
    """The CPU's model name (``/proc/cpuinfo`` where there is one)."""
    cpuinfo = Path("/proc/cpuinfo")
    if cpuinfo.is_file():
        for line in cpuinfo.read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    return platform.processor() or platform.machine()


def machine_info(device: str | torch.device = "cpu") -> dict[str, str | int]:
    """The CPU, torch's CPU kernel level, its thread count, the GPU learning on (if any), and
    the versions of the packages whose arithmetic a run's numbers depend on."""
    device = torch.device(device)
    info: dict[str, str | int] = {
        "cpu": cpu_model(),
        "cpu_capability": torch.backends.cpu.get_cpu_capability(),
        "torch_threads": torch.get_num_threads(),
        "device": str(device),
    }
    if device.type == "cuda":
        info["gpu"] = torch.cuda.get_device_name(device)
    for package in PACKAGES:
        try:
            info[package] = metadata.version(package)
        except metadata.PackageNotFoundError:
            info[package] = "not installed"
    return info
