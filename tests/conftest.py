"""Test-session settings: headless rendering before anything imports MuJoCo."""

import os

# MuJoCo picks its OpenGL backend when first imported; tests run without a display.
os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("MPLBACKEND", "Agg")
