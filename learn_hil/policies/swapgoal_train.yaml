# Experiment: the 8ecaca8f recipe (clip10_train.yaml, same seed and warm start) with Swap Goal 70 % of the training
# worlds (was 55 %; Straight Line 20 %, was 35 %):
#   learn-hil train learn_hil/policies/swapgoal_train.yaml --out /work/train_swapgoal
# Result (2026-12-13, 30 min on one core): average.pt (iterations 7-13) on 50 held-out Swap Goal trials 0.682
# (8ecaca8f 0.703) - not shipped.
base: clip10_train.yaml  # this recipe, with the keys below changed
scenarios:
  weights:
    straight-line: 0.2
    swap-goal: 0.7
    hover: 0.1
