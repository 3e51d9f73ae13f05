"""Provenance (``harness.log.provenance``): the keys a run records, all strings; ROOT
is the repository; the code fingerprint follows walking's and harness's sources and
walking's data files, and nothing else."""

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

import harness
from harness.log import provenance as prov

REPO = Path(__file__).resolve().parents[3]


@pytest.fixture
def fresh_fingerprint():
    """code_fingerprint is cached per process: clear it around a test that moves ROOT."""
    prov.code_fingerprint.cache_clear()
    yield prov.code_fingerprint
    prov.code_fingerprint.cache_clear()


@pytest.fixture
def tree(tmp_path, monkeypatch, fresh_fingerprint):
    """A small source tree as ROOT: walking/ and harness/ with code and data."""
    files = {"walking/a.py": "A = 1\n", "walking/sub/b.py": "B = 2\n",
             "harness/c.py": "C = 3\n", "walking/robots/r/joints.csv": "name,kp\nj,1\n",
             "walking/robots/r/robot.toml": "name = 'r'\n", "walking/notes.md": "notes\n",
             "harness/table.csv": "x\n1\n", "tests/test_a.py": "def test(): pass\n"}
    for name, text in files.items():
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_text(text)
    monkeypatch.setattr(prov, "ROOT", tmp_path)
    return tmp_path


def digest() -> str:
    prov.code_fingerprint.cache_clear()
    return prov.code_fingerprint()["code_sha256"]


def test_root_is_the_repository():
    assert prov.ROOT == REPO
    assert (prov.ROOT / "walking").is_dir() and (prov.ROOT / "harness").is_dir()
    assert (prov.ROOT / "pyproject.toml").is_file()


def test_the_fingerprint_is_a_sha256_and_the_package_versions(fresh_fingerprint):
    fingerprint = fresh_fingerprint()
    assert re.fullmatch(r"[0-9a-f]{64}", fingerprint["code_sha256"])
    assert set(fingerprint) == {"code_sha256", *(f"version_{p}" for p in prov.PACKAGES)}
    assert fingerprint["version_numpy"] == __import__("numpy").__version__
    assert fresh_fingerprint() is fingerprint  # cached: computed once per process


@pytest.mark.parametrize("name", ["walking/a.py", "walking/sub/b.py", "harness/c.py",
                                  "walking/robots/r/joints.csv",
                                  "walking/robots/r/robot.toml"])
def test_changing_a_source_or_data_file_changes_the_digest(tree, name):
    before = digest()
    assert digest() == before  # deterministic
    path = tree / name
    path.write_text(path.read_text() + "# changed\n")
    assert digest() != before


@pytest.mark.parametrize("name", ["walking/notes.md", "harness/table.csv", "tests/test_a.py"])
def test_other_files_do_not_change_the_digest(tree, name):
    before = digest()
    (tree / name).write_text("something else\n")
    assert digest() == before


def test_a_new_or_renamed_module_changes_the_digest(tree):
    before = digest()
    (tree / "harness" / "c.py").rename(tree / "harness" / "d.py")  # same bytes, new path
    renamed = digest()
    assert renamed != before
    (tree / "walking" / "e.py").write_text("")
    assert digest() != renamed


def test_provenance_records_strings_under_the_documented_keys():
    record = prov.provenance(7)
    assert all(isinstance(v, str) for v in record.values())
    expected = {"code_sha256", "git_sha", "git_dirty", "seed", "python", "platform",
                "machine", "cpu_count", "cpu", "numpy_simd", "command"}
    assert expected <= set(record)
    assert {f"version_{p}" for p in prov.PACKAGES} <= set(record)
    assert {k for k in record if k.startswith("env_")} == {
        "env_OMP_NUM_THREADS", "env_OPENBLAS_NUM_THREADS", "env_OPENBLAS_CORETYPE",
        "env_MUJOCO_GL", "env_NPY_DISABLE_CPU_FEATURES"}
    assert record["seed"] == "7" and record["git_dirty"] in ("true", "false", "unknown")
    try:
        head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=REPO, capture_output=True,
                              text=True, check=True).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        head = "unknown"
    assert record["git_sha"] == head


def test_outside_a_git_checkout_the_git_state_is_unknown(tree):
    record = prov.provenance(0)
    assert record["git_sha"] == "unknown" and record["git_dirty"] == "unknown"


def _fresh(code: str, **env: str) -> str:
    """What ``code`` prints in a new interpreter with ``env`` (the pinned variables
    unset unless given)."""
    environ = {k: v for k, v in os.environ.items()
               if k not in ("NPY_DISABLE_CPU_FEATURES", "OPENBLAS_CORETYPE")}
    environ.update(env)
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=True, env=environ, cwd=REPO).stdout.strip()


def test_importing_the_harness_pins_numpys_simd_kernels_below_avx512():
    """Set before NumPy is imported, so NumPy dispatches no AVX-512 target (whatever
    the CPU), and the provenance says which it uses."""
    code = ("import harness, os; from harness.log.provenance import numpy_simd; "
            "print(os.environ['NPY_DISABLE_CPU_FEATURES']); print(numpy_simd())")
    pin, simd = _fresh(code).splitlines()
    assert pin == harness.KERNEL_ENV["NPY_DISABLE_CPU_FEATURES"]
    assert simd != "unknown"
    assert not {"X86_V4", "AVX512_ICL", "AVX512_SPR"} & set(simd.split())


def test_importing_the_harness_pins_openblas_to_haswell_where_the_cpu_runs_it():
    flags = next((line for line in Path("/proc/cpuinfo").read_text().splitlines()
                  if line.startswith("flags")), "") if Path("/proc/cpuinfo").exists() else ""
    expected = "Haswell" if {"avx2", "fma"} <= set(flags.split()) else "unset"
    code = "import harness, os; print(os.environ.get('OPENBLAS_CORETYPE', 'unset'))"
    assert _fresh(code) == expected


def test_a_kernel_setting_of_ones_own_is_kept():
    code = ("import harness, os; print(repr(os.environ['NPY_DISABLE_CPU_FEATURES']), "
            "os.environ['OPENBLAS_CORETYPE'])")
    assert _fresh(code, NPY_DISABLE_CPU_FEATURES="", OPENBLAS_CORETYPE="Zen") == "'' Zen"


def test_the_git_state_is_read_once_per_process_and_checkout(monkeypatch, tmp_path):
    calls = []
    monkeypatch.setattr(prov, "_git", lambda *args: calls.append(args) or "abc\n")
    prov._git_state.cache_clear()
    try:
        first, second = prov.provenance(1), prov.provenance(2)
        assert first["git_sha"] == second["git_sha"] == "abc" and len(calls) == 2
        monkeypatch.setattr(prov, "ROOT", tmp_path)  # another checkout: read again
        prov.provenance(3)
        assert len(calls) == 4
    finally:
        prov._git_state.cache_clear()
