# Experiment: rvleg_train.yaml with a linear class-K function (expert.class_k_power 1, reference cubic), which
# brakes earlier and more smoothly; seed 18:
#   learn-hil train learn_hil/policies/rvlin_train.yaml --out /work/train_rvlin
# The expert alone on 50 Swap Goal trials: 0.990 / 0.960.
# Result (2026-12-13, 23 min on one core): average.pt (iterations 7-13) on 50 held-out Swap Goal trials 0.772 / 0.280
# (the cubic rvleg_train.yaml 0.858): the earlier braking teaches a student that hits more obstacles (0.180) - not shipped.
base: rvleg_train.yaml  # this recipe, with the keys below changed
expert:
  class_k_power: 1  # linear class-K function (reference cubic)
