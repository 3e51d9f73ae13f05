"""How the walking framework drives a humanoid (COMAN): numpy-only glue.

- ``geometry``: where the models' masses sit on the robot (sole, hip, leg and
  torso offsets) and which waist the leg-mass references assume;
- ``frames``: measurements in the plan frame from joint encoders, IMU attitude and
  ankle force/torque sensors, anchored at the planned support foot;
- ``command``: the humanoid's command strategy, waist and feet targets within a
  control period from the model's solution;
- ``ik``: the joint targets for those waist and feet targets (closed-form leg IK).
"""
