# The second leg of the faster-and-wider expert (gm1_train.yaml -> this file -> gm1leg3_train.yaml): gm1_train.yaml
# continued from its average gm1_13023d03.pt with training seed 14:
#   learn-hil train learn_hil/policies/gm1leg2_train.yaml --out /work/train_gm1leg2
# Result (2026-12-13, 22 min on one core): average.pt (iterations 7-13) = gm1leg2_4a416b28.pt, 50 held-out trials:
# Swap Goal 0.770 / 0.260 (sweep seed 1: 0.833), Straight Line 0.990 / 0.920; hover 0.071-0.073 m.
base: gm1_train.yaml  # this recipe, with the keys below changed
seed: 14
init_checkpoint: gm1_13023d03.pt
init_checkpoint_hash: 13023d03
