# Continuation of the previous default (728f1700, round3_728f1700.pt) with a capped tracking pull in the expert: the SBC's
# tracking PD sees its position error capped at 1.0 m (SBCConfig.max_tracking_error_m), so a drone
# held back behind an obstacle is not pulled ever harder into it while its reference runs on (the
# labels in those lagging states become easier to fit), plus the perception-aware expert:
#   learn-hil train learn_hil/policies/cap1_train.yaml --out /work/train_cap1_train
# Result (2026-12-13, 14 iterations, 15 min on one core): best.pt = iteration 9 (662f8b4b) on 50 held-out trials:
# Swap Goal 0.645 (728f1700: 0.598), Straight Line 0.915 (728f1700: 0.943); iteration 13: Swap Goal 0.608. The expert
# itself (20 trials): Swap Goal 0.969, Straight Line 0.994. Iteration 9 is committed as cap1_662f8b4b.pt: the
# fourth leg of the shipped chain (contact_cap1_train.yaml continues from it).
base: cap_train.yaml  # this recipe, with the keys below changed
seed: 6
evaluation:
  seed: 600000
expert:
  max_tracking_error_m: 1.0
