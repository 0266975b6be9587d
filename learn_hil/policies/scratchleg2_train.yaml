# Experiment: how many legs of the shipped recipe does a from-scratch start need to reach shipped quality? One leg of
# dropcol_train.yaml (seed 31) from scratch1h's average (scratch1h_d8b03f97.pt, recipe scratch1h_train.yaml: 34 min
# from nothing, Swap Goal 0.775 / seed 1: 0.835):
#   learn-hil train learn_hil/policies/scratchleg2_train.yaml --out /work/train_scratchleg2
# Result (2026-12-13, tenth session; 22 min on one core next to another run): average.pt (iterations 7-13, hash
# 71f21c59, kept as scratchleg2_71f21c59.pt) on 50 held-out Swap Goal trials 0.805 / 0.340 (its start 0.775 / 0.180).
base: dropcol_train.yaml  # this recipe, with the keys below changed
seed: 31
init_checkpoint: scratch1h_d8b03f97.pt
init_checkpoint_hash: d8b03f97
