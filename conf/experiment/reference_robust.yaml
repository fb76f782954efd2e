# @package _global_
# The shipped policy's teacher data (BENCHMARKS.md "Learning", 2026-12-24): the direct changes
# of experiment=reference_transitions, recorded under the paper's two perturbations its clones
# fell under: U[0, d] ms control delays (d from 0 in the first environment to 17.5 ms in the
# last) and one drive at half its gain in each of the first 12 of 16 environments, so that each
# of the twelve drives is weak somewhere (with 4 of 8 weakened, none of them the evaluated knee,
# the clone still fell with the weak knee; with all twelve its hCPPO policies walk through it).
#   gcpo gen-reference experiment=reference_robust controller=trot_force_torque
#   python benchmarks/slow/learning.py ... --reference-override experiment=reference_robust
defaults:
  - reference_transitions

gen_reference:
  num_envs: 16
  delay_ms: 17.5
  weak_drives: {share: 0.75, gain: 0.5}
