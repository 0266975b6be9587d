# The first leg of the faster-and-wider expert (the chain contact_cap1_train.yaml -> this file -> gm1leg2_train.yaml):
# the 8ecaca8f recipe (clip10_train.yaml, same seed and warm start 7820f6bf) with a training expert of class-K gain
# 1.0 (reference 0.2) that keeps 8 cm from obstacle surfaces (reference 5 cm, 4 mm more than the collision radius):
# expert.class_k_gain, expert.obstacle_margin_m. The expert alone, 20 Swap Goal trials: 0.994 (reference-gain ToF-view
# expert 0.969, incomplete 0.20; gain 0.2 at 8 cm 0.831).
#   learn-hil train learn_hil/policies/gm1_train.yaml --out /work/train_gm1
# Result (2026-12-13, 22 min on one core): average.pt (iterations 7-13) = gm1_13023d03.pt, 50 held-out Swap Goal
# trials 0.735 (8ecaca8f 0.703): obstacle contacts 0.188 (was 0.258), incomplete 0.04 (was 0.16), quad-quad 0.190.
base: clip10_train.yaml  # this recipe, with the keys below changed
expert:
  class_k_gain: 1.0  # the barrier's class-K gain (reference 0.2)
  obstacle_margin_m: 0.08  # distance kept from obstacle surfaces (reference 0.05)
