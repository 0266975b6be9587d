# Experiment: the 8ecaca8f recipe (clip10_train.yaml, same seed and warm start) run for 18 iterations instead of 14,
# averaging iterations 7-17 (11 instead of 7):
#   learn-hil train learn_hil/policies/long_train.yaml --out /work/train_long
# Result (2026-12-13, 30 min on one core): average.pt on 50 held-out trials: Swap Goal 0.680, Straight Line
# 0.973 / 0.820 (8ecaca8f 0.703 and 0.975 / 0.820) - not shipped.
base: clip10_train.yaml  # this recipe, with the keys below changed
dagger:
  iterations: 18
