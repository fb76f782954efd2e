# Every scenario, one after another, for the policy and the trot controller; one combined table.
defaults:
  - tracking
  - delay
  - weak_actuator
  - gravity
  - push
  - payload
  - control_rate
  - constraints
