"""Shared by the benchmark scripts: timing, the machine record, the Rust ``workloads`` binary."""

from __future__ import annotations

import json
import os
import platform
import statistics
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]
WORKLOADS = ROOT / "target" / "release" / "workloads"


def timed(fn: Callable[[], Any], repeats: int, warmup: int = 1,
          clock: Callable[[], float] = time.perf_counter) -> tuple[list[float], Any]:
    """Times (s, wall time unless ``clock`` is another, e.g. ``time.process_time``) of
    ``repeats`` calls of ``fn`` after ``warmup`` untimed ones, and the last result."""
    result = None
    for _ in range(warmup):
        result = fn()
    times = []
    for _ in range(repeats):
        start = clock()
        result = fn()
        times.append(clock() - start)
    return times, result


def median(values: list[float]) -> float:
    """The median."""
    return float(statistics.median(values))


def load_average() -> float:
    """1-minute load average."""
    return os.getloadavg()[0]


def wait_for_quiet(max_load: float | None, timeout: float = 900.0) -> None:
    """Blocks until the 1-minute load is below ``max_load`` (None: does not wait)."""
    if max_load is None:
        return
    start = time.monotonic()
    while load_average() >= max_load and time.monotonic() - start < timeout:
        print(f"  waiting: load {load_average():.2f} >= {max_load}", file=sys.stderr, flush=True)
        time.sleep(20.0)


def _run(command: list[str]) -> str:
    try:
        return subprocess.run(command, capture_output=True, text=True, check=True,
                              cwd=ROOT).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return ""


def machine() -> dict[str, Any]:
    """CPU model, cores, load, OS and the versions of what is being compared."""
    model = ""
    for line in _run(["lscpu"]).splitlines():
        if line.startswith("Model name:"):
            model = line.split(":", 1)[1].strip()
    info: dict[str, Any] = {
        "cpu": model or platform.processor(),
        "cores": os.cpu_count(),
        "uptime": _run(["uptime"]),
        "load_1min": round(load_average(), 2),
        "python": platform.python_version(),
        "platform": platform.platform(),
        "git": _run(["git", "rev-parse", "--short", "HEAD"])
        + (" (dirty)" if _run(["git", "status", "--porcelain", "--untracked-files=no"]) else ""),
    }
    for name in ("ppr", "numpy", "scipy", "numba"):
        try:
            info[name] = __import__(name).__version__
        except ImportError:
            info[name] = None
    return info


def print_machine(info: dict[str, Any]) -> None:
    """The machine record, one line each."""
    print(f"machine: {info['cpu']}, {info['cores']} cores; {info['platform']}")
    print(f"  {info['uptime']}")
    versions = ", ".join(f"{k} {info[k]}" for k in ("python", "ppr", "numpy", "scipy", "numba"))
    print(f"  {versions}; git {info['git']}")


def rust_workloads(args: list[str], build: bool = True) -> dict[str, Any] | None:
    """Runs ``target/release/workloads ARGS`` (building it first with cargo, which is a no-op
    when it is up to date) and returns its JSON, or None (with a message) if it cannot."""
    if build:
        try:
            subprocess.run(["cargo", "build", "--release", "-q", "-p", "ppr-benches",
                            "--bin", "workloads"], cwd=ROOT, check=True, capture_output=True,
                           text=True)
        except OSError as exc:
            print(f"  (could not run cargo: {exc})", file=sys.stderr)
        except subprocess.CalledProcessError as exc:
            print(f"  (could not build the Rust workloads binary:\n{exc.stderr})",
                  file=sys.stderr)
    if not WORKLOADS.exists():
        print(f"  ({WORKLOADS} missing: cargo build --release -p ppr-benches --bin workloads)",
              file=sys.stderr)
        return None
    out = subprocess.run([str(WORKLOADS), *args], capture_output=True, text=True, check=True)
    return json.loads(out.stdout)


def fmt_time(seconds: float) -> str:
    """Seconds with a readable unit."""
    if seconds < 1e-3:
        return f"{seconds * 1e6:8.1f} us"
    if seconds < 1.0:
        return f"{seconds * 1e3:8.2f} ms"
    return f"{seconds:8.3f} s "
