"""COMAN, the humanoid of the paper's Table 2, simulated in MuJoCo.

- ``figures``: the CSV tables of COMAN's description (numpy only);
- ``constants``: joint, body, site, geom and sensor names;
- ``kinematics``: closed-form leg IK and FK in the waist frame (numpy only);
- ``model``: the MuJoCo model generated with ``MjSpec`` and its settings;
- ``humanoid``: the ``ComanHumanoid`` simulator backend;
- ``sensors``: ZMP from the ankle F/T sensors, waist attitude from the IMU, falls;
- ``summary``: masses, sizes and three-mass parameters of the compiled model.

Submodules are imported on demand, so the numpy-only ones do not load MuJoCo.
"""
