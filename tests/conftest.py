"""Test-session settings: headless rendering before anything imports MuJoCo, and
NumPy's and OpenBLAS's kernels pinned (``harness``) before anything imports NumPy."""

import os

# MuJoCo picks its OpenGL backend when first imported; tests run without a display.
os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("MPLBACKEND", "Agg")

import harness  # noqa: E402, F401  (the kernel pin: in-process trials as the CLI's)
