# @package _global_
# gen-reference's default schedule followed by direct changes between the task's axes (forward,
# sideways, turning) without a fresh stance between them, as task=walk_omni changes them every
# 2.5 s and scenario=tracking goes from 0.8 m/s straight to 0.3 m/s sideways and on to a turn.
# The default schedule restarts before every sideways and turning segment; a clone of it stood
# or fell on such changes (BENCHMARKS.md "Learning", ninth session of 2026-12-17: with direct
# changes the one-update clone's lateral RMS 0.278 -> 0.196 and yaw 0.474 -> 0.149).
#   gcpo gen-reference experiment=reference_transitions controller=trot_force_torque
#   python benchmarks/slow/learning.py ... --reference-override experiment=reference_transitions
gen_reference:
  schedule:
    - {command: [0.0, 0.0, 0.0], duration_s: 1.0}
    - {command: [0.25, 0.0, 0.0], duration_s: 3.0}
    - {command: [0.0, 0.0, 0.0], duration_s: 1.5}
    - {command: [0.15, 0.0, 0.0], duration_s: 3.0}
    - {command: [0.0, 0.0, 0.0], duration_s: 1.5}
    - {command: [0.5, 0.0, 0.0], duration_s: 4.0}
    - {command: [0.25, 0.0, 0.0], duration_s: 3.0}
    - {command: [0.0, 0.0, 0.0], duration_s: 1.5}
    - {command: [0.35, 0.0, 0.0], duration_s: 3.0}
    - {command: [0.0, 0.0, 0.0], duration_s: 1.5}
    - {command: [0.25, 0.0, 0.0], duration_s: 3.0}
    - {command: [0.5, 0.0, 0.0], duration_s: 4.0}
    - {command: [0.0, 0.0, 0.0], duration_s: 1.5}
    - {command: [0.65, 0.0, 0.0], duration_s: 4.0}
    - {command: [0.0, 0.0, 0.0], duration_s: 1.0, restart: true}
    - {command: [0.8, 0.0, 0.0], duration_s: 5.0}
    - {command: [0.8, 0.0, 0.0], duration_s: 4.0, restart: true}
    - {command: [0.0, 0.0, 0.0], duration_s: 1.0, restart: true}
    - {command: [0.0, 0.3, 0.0], duration_s: 4.0}
    - {command: [0.0, 0.0, 0.0], duration_s: 1.0, restart: true}
    - {command: [0.0, -0.3, 0.0], duration_s: 4.0}
    - {command: [0.0, 0.0, 0.0], duration_s: 1.0, restart: true}
    - {command: [0.0, 0.0, 0.5], duration_s: 3.0}
    - {command: [0.0, 0.0, 0.0], duration_s: 1.0, restart: true}
    - {command: [0.0, 0.0, -0.5], duration_s: 3.0}
    # the direct changes (no restart): every axis into every other, at the task's speeds
    - {command: [0.5, 0.0, 0.0], duration_s: 3.0}
    - {command: [0.8, 0.0, 0.0], duration_s: 3.0}
    - {command: [0.0, 0.3, 0.0], duration_s: 4.0}
    - {command: [0.0, 0.0, 0.5], duration_s: 3.0}
    - {command: [0.25, 0.0, 0.0], duration_s: 3.0}
    - {command: [0.0, -0.3, 0.0], duration_s: 4.0}
    - {command: [0.0, 0.0, -0.5], duration_s: 3.0}
    - {command: [0.0, 0.3, 0.0], duration_s: 3.0}
    - {command: [0.5, 0.0, 0.0], duration_s: 3.0}
    - {command: [0.0, 0.0, 0.5], duration_s: 3.0}
    - {command: [0.0, -0.3, 0.0], duration_s: 3.0}
    - {command: [0.0, 0.0, 0.0], duration_s: 1.5}
