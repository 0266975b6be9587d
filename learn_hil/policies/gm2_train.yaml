# Experiment: gm1_train.yaml with the training expert's class-K gain 2.0 instead of 1.0 (8 cm from obstacles;
# the expert alone, 20 Swap Goal trials: 1.000):
#   learn-hil train learn_hil/policies/gm2_train.yaml --out /work/train_gm2
# Result (2026-12-13, 21 min on one core): average.pt (iterations 7-13, hash a560d6a1) on 50 held-out Swap Goal
# trials 0.703 (gain 1.0: 0.735): quad-quad contacts 0.217 - not shipped.
base: clip10_train.yaml  # this recipe, with the keys below changed
expert:
  class_k_gain: 2.0  # the barrier's class-K gain (reference 0.2)
  obstacle_margin_m: 0.08  # distance kept from obstacle surfaces (reference 0.05)
