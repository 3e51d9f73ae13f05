"""Test-session settings: headless rendering before anything imports MuJoCo, and
NumPy's SIMD kernels pinned (``harness``) before anything imports NumPy."""

import os

# MuJoCo picks its OpenGL backend when first imported; tests run without a display.
os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("MPLBACKEND", "Agg")

import harness  # noqa: E402, F401  (sets NPY_DISABLE_CPU_FEATURES: in-process trials as the CLI's)
