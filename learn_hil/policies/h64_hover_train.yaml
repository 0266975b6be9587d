# Candidate: h64_train.yaml with hover worlds weighted up (0.25), to see whether the H = 64 actor's
# upward drift in hover.yaml goes away:
#   learn-hil train learn_hil/policies/h64_hover_train.yaml --out /work/train_h64b
# Result (2026-12-13): hovers (0.047-0.060 m in hover.yaml), but best.pt = iteration 10 on 50 held-out trials:
# Swap Goal 0.570, Straight Line 0.887 (shipped 0.598, 0.943) - not shipped.
base: h64_train.yaml  # this recipe, with the keys below changed
seed: 9
dagger:
  iterations: 16
scenarios:
  weights: {straight-line: 0.3, swap-goal: 0.45, hover: 0.25}
