# Experiment: the 8ecaca8f recipe (clip10_train.yaml, same seed and warm start) with a training expert of class-K
# gain 0.5 that keeps 8 cm from obstacle surfaces (expert.class_k_gain, expert.obstacle_margin_m; reference 0.2 and
# 5 cm, 4 mm more than the collision radius). The expert alone, 20 Swap Goal trials: 1.000 (at gain 0.2 and 8 cm: 0.831).
#   learn-hil train learn_hil/policies/gm05_train.yaml --out /work/train_gm05
# Result (2026-12-13, 23 min on one core): average.pt (iterations 7-13, hash a2cc8c6f) on 50 held-out Swap Goal
# trials 0.718 (8ecaca8f 0.703): obstacle contacts 0.223 (was 0.258), incomplete 0.18 - not shipped.
base: clip10_train.yaml  # this recipe, with the keys below changed
expert:
  class_k_gain: 0.5  # the barrier's class-K gain (reference 0.2)
  obstacle_margin_m: 0.08  # distance kept from obstacle surfaces (reference 0.05)
