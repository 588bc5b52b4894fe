"""The machine a benchmark ran on, as one line, and the load a benchmark may run
beside (imported by the benchmark scripts)."""

from __future__ import annotations

import contextlib
import os
import platform
import subprocess
import sys
from collections.abc import Iterator
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text(encoding="utf-8").splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def _version(package: str) -> str:
    try:
        return version(package)
    except PackageNotFoundError:
        return "-"


def describe() -> str:
    """``machine: CPU model, N CPUs, OS, Python, OR-Tools, cpfleet, load average``."""
    load = "n/a"
    if hasattr(os, "getloadavg"):
        load = " ".join(f"{x:.2f}" for x in os.getloadavg())
    return (
        f"machine: {_cpu_model()}, {os.cpu_count()} CPUs, {platform.system()} "
        f"{platform.release()}, Python {platform.python_version()}, "
        f"OR-Tools {_version('ortools')}, cpfleet {_version('cpfleet')}; "
        f"load average (1, 5, 15 min) {load}"
    )


@contextlib.contextmanager
def busy_processes(n: int) -> Iterator[None]:
    """``n`` processes that each keep a core busy while the block runs (the load
    of a shared machine), killed when it ends."""
    hogs = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(n)]
    try:
        yield
    finally:
        for p in hogs:
            p.kill()
            p.wait()
