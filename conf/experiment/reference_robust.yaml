# @package _global_
# The shipped policy's teacher data (BENCHMARKS.md "Learning", 2026-12-24; the shipped policy's
# teacher since 2026-12-25 is controller=trot_long_overlap): the direct changes
# of experiment=reference_transitions, recorded under the paper's two perturbations its clones
# fell under: U[0, d] ms control delays (d from 0 in the first environment to 17.5 ms in the
# last) and one drive at half its gain in each of the first 12 of 24 environments, so that each
# of the twelve drives is weak somewhere (with 4 of 8 weakened, none of them the evaluated knee,
# the clone still fell with the weak knee) and half the data is nominal (with 12 of 16 weak,
# none of the seed-0 run's four kept policies tracked to 0.10 m/s; with 12 of 24 its final one
# did, 0.097 m/s settled RMS at 0.8 m/s). 960 k pairs.
#   gcpo gen-reference experiment=reference_robust controller=trot_long_overlap
#   python benchmarks/slow/learning.py ... --reference-override experiment=reference_robust
defaults:
  - reference_transitions

gen_reference:
  num_envs: 24
  delay_ms: 17.5
  weak_drives: {share: 0.5, gain: 0.5}
