# Experiment: a second leg of the radio-view chain, rvleg_train.yaml from its result (rvleg_e38a206b.pt) with seed 20:
#   learn-hil train learn_hil/policies/rvleg2s20_train.yaml --out /work/train_rvleg2s20
# Result (2026-12-13, 25 min on one core): average.pt (iterations 7-13, hash 1b468d4a) on 50 held-out trials:
# Swap Goal 0.890 / 0.520 (sweep seed 1: 0.900 / 0.580), Straight Line 0.998 / 0.980,
# hover 0.020-0.023 m; kept as rvleg2s20_1b468d4a.pt, the warm start of the third leg.
base: rvleg_train.yaml  # this recipe, with the keys below changed
seed: 20
init_checkpoint: rvleg_e38a206b.pt
init_checkpoint_hash: e38a206b
