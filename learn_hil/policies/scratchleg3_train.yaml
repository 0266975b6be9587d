# Experiment: the third leg of the from-scratch chain (scratch1h_train.yaml -> scratchleg2_train.yaml -> this), one leg of
# default_train.yaml (seed 33) from scratchleg2's average (scratchleg2_71f21c59.pt):
#   learn-hil train learn_hil/policies/scratchleg3_train.yaml --out /work/train_scratchleg3
# Result (2026-12-13, tenth session; 23 min on one core next to another run): average.pt (iterations 7-13, hash
# 3bcabc8c) on 50 held-out Swap Goal trials 0.845 / 0.340 (its start 0.805 / 0.340; the chain from nothing: 0.775 ->
# 0.805 -> 0.845, about 0.035 a leg).
base: default_train.yaml  # this recipe, with the keys below changed
seed: 33
init_checkpoint: scratchleg2_71f21c59.pt
init_checkpoint_hash: 71f21c59
