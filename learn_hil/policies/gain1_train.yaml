# Experiment: the 8ecaca8f recipe (clip10_train.yaml, same seed and warm start) with a more aggressive training
# expert: the barrier's class-K gain 1.0 instead of the reference 0.2 (expert.class_k_gain). The expert alone
# (20 Swap Goal trials, ToF view, pull cap): 0.969 at 0.2 (incomplete 0.20), 1.000 at 0.5, 1.0, 2.0, 5.0; 0.662 at 0.1.
#   learn-hil train learn_hil/policies/gain1_train.yaml --out /work/train_gain1
# Result (2026-12-13, 20 min on one core): average.pt (iterations 7-13, hash 35e92035) on 50 held-out Swap Goal
# trials 0.705 (8ecaca8f 0.703): incomplete 0.02 (was 0.16), but quad-quad contacts 0.158 (was 0.105) - not shipped.
base: clip10_train.yaml  # this recipe, with the keys below changed
expert:
  class_k_gain: 1.0  # the barrier's class-K gain (reference 0.2)
