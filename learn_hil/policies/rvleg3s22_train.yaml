# Experiment: a third leg of the radio-view chain, rvleg_train.yaml from the second leg default.pt (1b468d4a) with seed 22:
#   learn-hil train learn_hil/policies/rvleg3s22_train.yaml --out /work/train_rvleg3s22
# Result (2026-12-13, 27 min on one core): average.pt (iterations 7-13, hash 30c57db5) on 50 held-out Swap Goal trials
# 0.873 / 0.480 (sweep seed 1: 0.910 / 0.620); its warm start 1b468d4a: 0.890 / 0.900 - the chain has levelled off; not shipped.
base: rvleg_train.yaml  # this recipe, with the keys below changed
seed: 22
init_checkpoint: rvleg2s20_1b468d4a.pt
init_checkpoint_hash: 1b468d4a
