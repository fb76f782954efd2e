# Shared by every stage: the environment's config groups, the seed and the run directories.
defaults:
  - sim: pybullet
  - robot: anymal
  - actuator: pd
  - randomization: none
  - constraints: paper
  - reward: paper
  - task: velocity
  - _self_

seed: 0

hydra:
  run:
    dir: outputs/${stage}/${now:%Y-%m-%d}/${now:%H-%M-%S}
  sweep:
    dir: outputs/${stage}/multirun/${now:%Y-%m-%d}/${now:%H-%M-%S}
    subdir: ${hydra.job.num}
  job:
    name: ${stage}
    chdir: false
