"""Simulator backends: the paper's model plant and (later) the MuJoCo humanoid."""
