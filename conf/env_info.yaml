# gcpo env-info: print the robot, the observation and action layout and the resolved config.
defaults:
  - base
  - _self_
  - experiment: null
  - debug: null

stage: env-info
