# Experiment: a fourth leg of the shipped chain, the c25874de recipe (gm1leg3_train.yaml) from the shipped policy
# c25874de with training seed 17:
#   learn-hil train learn_hil/policies/gm1leg4_train.yaml --out /work/train_gm1leg4
# Result (2026-12-13, 23 min on one core): average.pt (iterations 7-13, hash 29be9ff2) on 50 held-out Swap Goal
# trials 0.825 / 0.380 (shipped c25874de 0.818 / 0.360): within the seed spread, so the chain has levelled off;
# not shipped (Straight Line, sweep seed 1 and hover not measured).
base: gm1leg3_train.yaml  # this recipe, with the keys below changed
seed: 17
init_checkpoint: gm1leg3_c25874de.pt
init_checkpoint_hash: c25874de
