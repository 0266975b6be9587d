# Experiment: the 8ecaca8f recipe (clip10_train.yaml, same seed and warm start) with the training expert's
# class-K gain 0.5 instead of the reference 0.2 (expert.class_k_gain; see gain1_train.yaml for the expert alone):
#   learn-hil train learn_hil/policies/gain05_train.yaml --out /work/train_gain05
# Result (2026-12-13, 21 min on one core): average.pt (iterations 7-13, hash 78bc2b23) on 50 held-out Swap Goal
# trials 0.720 (8ecaca8f 0.703): incomplete 0.02 (was 0.16), obstacle contacts 0.250 (was 0.258) - not shipped.
base: clip10_train.yaml  # this recipe, with the keys below changed
expert:
  class_k_gain: 0.5  # the barrier's class-K gain (reference 0.2)
