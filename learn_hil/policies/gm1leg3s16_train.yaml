# Experiment: the c25874de recipe (gm1leg3_train.yaml) with training seed 16 instead of 15:
#   learn-hil train learn_hil/policies/gm1leg3s16_train.yaml --out /work/train_gm1leg3s16
# Result (2026-12-13, 21 min on one core): average.pt (iterations 7-13, hash 1de92589) on 50 held-out trials:
# Swap Goal 0.812 / 0.360 (sweep seed 1: 0.812), Straight Line 1.000 / 1.000, hover 0.018-0.024 m. The shipped
# seed 15: 0.818 / 0.360 (seed 1: 0.843) - the same within the seed spread; not shipped.
base: gm1leg3_train.yaml  # this recipe, with the keys below changed
seed: 16
