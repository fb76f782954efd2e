# MuJoCo (the `mujoco` package): one model and data per environment instance, the robot as
# MJCF from the same description (gcpo_cli/robot/mjcf.py; where the engines differ is said there).
defaults:
  - pybullet
  - _self_
backend: mujoco
