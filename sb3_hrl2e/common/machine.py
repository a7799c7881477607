"""What a run's arithmetic depended on: the CPU, the BLAS kernel path and the library versions.

A run repeats bit for bit only on the same kernels. MKL picks its matrix kernels by CPU (AVX-512 on
an Intel Xeon, a generic path on an AMD EPYC) unless ``MKL_CBWR`` pins one, and the ant's contacts carry a
last-bit difference of the policy's output into another walk within an episode. The same start,
weights equal bit for bit, played 20 evaluation episodes to means of -23993.6 (MKL's default,
AVX-512), -23994.8 (``MKL_CBWR=AVX2``) and -24003.3 (``MKL_CBWR=COMPATIBLE``) on one Intel Xeon
(``docs/results/fig3/rounds.md``, round R). :func:`machine_info` records what decides that, so
that two runs' numbers can be told apart by their machines rather than guessed at.
"""

from __future__ import annotations

import os
import platform
from importlib import metadata
from typing import Any, Optional

#: the machine record of a zoo run, in its ``<env name>/`` folder beside the zoo's ``config.yml``
MACHINE_FILE = "machine.yml"
#: environment variables that change the kernels or the threads a run computes with
KERNEL_VARIABLES = ("MKL_CBWR", "MKL_NUM_THREADS", "OMP_NUM_THREADS", "CUBLAS_WORKSPACE_CONFIG")
#: distributions whose version goes in the record
PACKAGES = ("torch", "numpy", "mujoco", "gymnasium", "gymnasium-robotics", "stable-baselines3", "sb3-contrib",
            "rl-zoo3", "sb3-hrl2e")
#: the CPU flags that decide MKL's default kernel path
KERNEL_FLAGS = ("avx2", "avx512f", "fma")


def _cpu(cpuinfo: str) -> tuple[str, list[str]]:
    """The CPU's model name and which of :data:`KERNEL_FLAGS` it has (from ``cpuinfo`` on Linux;
    elsewhere ``platform.processor()`` and no flags)."""
    try:
        with open(cpuinfo) as f:
            lines = f.read().splitlines()
    except OSError:
        return platform.processor() or platform.machine(), []
    fields = {}
    for line in lines:
        key, sep, value = line.partition(":")
        if sep and key.strip() not in fields:
            fields[key.strip()] = value.strip()
    flags = set(fields.get("flags", "").split())
    return fields.get("model name", platform.processor() or platform.machine()), [f for f in KERNEL_FLAGS if f in flags]


def _version(package: str) -> Optional[str]:
    try:
        return metadata.version(package)
    except metadata.PackageNotFoundError:
        return None


def machine_info(cpuinfo: str = "/proc/cpuinfo") -> dict[str, Any]:
    """The machine a run computes on, as plain values (YAML- and JSON-ready):

    ``cpu`` (model name), ``cpu_flags`` (those of :data:`KERNEL_FLAGS` it has), ``logical_cpus``,
    ``platform``, ``python``, ``torch_threads``, ``mkl`` (whether torch computes with MKL),
    ``cuda_device`` (None without a GPU), ``environment`` (each of :data:`KERNEL_VARIABLES` that is
    set) and ``packages`` (the installed version of each of :data:`PACKAGES`, None where absent).
    """
    import torch

    cpu, flags = _cpu(cpuinfo)
    return {
        "cpu": cpu,
        "cpu_flags": flags,
        "logical_cpus": os.cpu_count(),
        "platform": platform.platform(),
        "python": platform.python_version(),
        "torch_threads": torch.get_num_threads(),
        "mkl": torch.backends.mkl.is_available(),
        "cuda_device": torch.cuda.get_device_name() if torch.cuda.is_available() else None,
        "environment": {name: os.environ[name] for name in KERNEL_VARIABLES if name in os.environ},
        "packages": {name: _version(name) for name in PACKAGES},
    }
