# @package _global_
# The forward-velocity task at 0.5 m/s (the learning benchmark's setting):
#   gcpo train experiment=forward algo=gcpo
defaults:
  - override /task: forward
task:
  command:
    forward: [0.5, 0.5]
