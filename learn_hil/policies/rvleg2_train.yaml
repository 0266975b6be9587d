# Experiment: a second leg of the radio-view chain, rvleg_train.yaml from its result (rvleg_e38a206b.pt) with seed 19
# (the shipped default_train.yaml is the same with seed 20):
#   learn-hil train learn_hil/policies/rvleg2_train.yaml --out /work/train_rvleg2
# Result (2026-12-13, 25 min on one core): average.pt (iterations 7-13, hash 2bca7501) on 50 held-out trials:
# Swap Goal 0.880 / 0.480 (sweep seed 1: 0.920 / 0.700).
base: rvleg_train.yaml  # this recipe, with the keys below changed
seed: 19
init_checkpoint: rvleg_e38a206b.pt
init_checkpoint_hash: e38a206b
