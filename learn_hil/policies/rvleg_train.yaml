# Experiment: a leg from the shipped policy c25874de with that recipe's expert (gm1leg3_train.yaml) taking
# its neighbors from the drone's radio table (expert.radio_view_only), as the student sees them; seed 18:
#   learn-hil train learn_hil/policies/rvleg_train.yaml --out /work/train_rvleg
# The expert alone on 50 Swap Goal trials: 0.990 / 0.960 (true-state neighbors: 0.995 / 0.980).
# Result (2026-12-13, 23 min on one core): average.pt (iterations 7-13) = rvleg_e38a206b.pt; 50 held-out trials:
# Swap Goal 0.858 / 0.400 (sweep seed 1: 0.905 / 0.700), Straight Line 0.993 / 0.940, hover 0.058-0.060 m
# (c25874de: 0.818 / 0.360, seed 1 0.843 / 0.460; 1.000 / 1.000; 0.021-0.024 m).
base: gm1leg3_train.yaml  # this recipe, with the keys below changed
seed: 18
init_checkpoint: gm1leg3_c25874de.pt
init_checkpoint_hash: c25874de
expert:
  radio_view_only: true  # the expert's neighbors are the radio table the student sees
