"""Where a result comes from: package versions, git state, platform, command line."""

import hashlib
import importlib.metadata
import os
import platform
import subprocess
import sys
from functools import cache
from pathlib import Path

from harness import cpuinfo

PACKAGES = ("tmh", "numpy", "scipy", "qpsolvers", "daqp", "clarabel", "mujoco", "pydantic",
            "typer", "mcap", "pandas", "matplotlib")
ROOT = Path(__file__).resolve().parents[2]


def _git(root: Path, *args: str) -> str | None:
    try:
        out = subprocess.run(["git", *args], cwd=root, capture_output=True, text=True,
                             timeout=10, check=True)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout


def _version(package: str) -> str:
    try:
        return importlib.metadata.version(package)
    except importlib.metadata.PackageNotFoundError:
        return "not installed"


@cache
def code_fingerprint() -> dict[str, str]:
    """What the results depend on besides the config: versions and the code itself.

    ``code_sha256`` hashes every ``.py`` file of ``walking`` and ``harness`` as it is
    on disk (committed or not) and the data files under ``walking`` (the packaged
    robot descriptions' CSV and TOML), each with its path, so a change to the
    controller or to COMAN's figures, or a renamed file, changes every trial key.
    """
    digest = hashlib.sha256()
    for path in sorted((ROOT / "walking").rglob("*.py")) + sorted((ROOT / "harness").rglob("*.py")):
        digest.update(path.relative_to(ROOT).as_posix().encode())
        digest.update(path.read_bytes())
    # the packaged robot descriptions are data the results depend on
    data = sorted((ROOT / "walking").rglob("*.csv")) + sorted((ROOT / "walking").rglob("*.toml"))
    for path in data:
        digest.update(path.relative_to(ROOT).as_posix().encode())
        digest.update(path.read_bytes())
    return {"code_sha256": digest.hexdigest(),
            **{f"version_{p}": _version(p) for p in PACKAGES}}


def numpy_simd() -> str:
    """NumPy's SIMD targets in this process: its baseline and the dispatched ones
    this CPU has and the environment left on (as ``numpy.show_runtime`` lists them)."""
    try:
        from numpy._core._multiarray_umath import (
            __cpu_baseline__,
            __cpu_dispatch__,
            __cpu_features__,
        )
    except ImportError:  # another NumPy layout
        return "unknown"
    return " ".join([*__cpu_baseline__, *(f for f in __cpu_dispatch__ if __cpu_features__.get(f))])


def _cpu() -> str:
    """The CPU's model name (Linux), else what ``platform`` says."""
    return cpuinfo("model name") or platform.processor() or "unknown"


@cache
def _git_state(root: Path) -> dict[str, str]:
    """The checkout's commit and whether its tree differs from it, read once per
    process and checkout, as :func:`code_fingerprint` reads the code: what a
    process runs is the code it imported, and the two ``git`` processes take about
    9 ms (2 of them this process's CPU), which every recorded trial paid before."""
    sha = (_git(root, "rev-parse", "HEAD") or "unknown").strip()
    status = _git(root, "status", "--porcelain")
    return {"git_sha": sha,
            "git_dirty": "unknown" if status is None else str(bool(status.strip())).lower()}


def provenance(seed: int) -> dict[str, str]:
    """Everything worth knowing about where and how a run was made (strings only)."""
    return {
        **code_fingerprint(),
        **_git_state(ROOT),
        "seed": str(seed),
        "python": sys.version.split()[0],
        "platform": platform.platform(),
        "machine": platform.machine(),
        "cpu_count": str(os.cpu_count()),
        "cpu": _cpu(),
        "numpy_simd": numpy_simd(),
        "command": " ".join(sys.argv),
        **{f"env_{k}": os.environ.get(k, "") for k in
           ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "OPENBLAS_CORETYPE", "MUJOCO_GL",
            "NPY_DISABLE_CPU_FEATURES")},
    }
