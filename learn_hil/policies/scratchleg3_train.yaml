# Experiment: the third leg of the from-scratch chain (scratch1h_train.yaml -> scratchleg2_train.yaml -> this), one leg of
# dropcol_train.yaml (seed 33) from scratchleg2's average (scratchleg2_71f21c59.pt):
#   learn-hil train learn_hil/policies/scratchleg3_train.yaml --out /work/train_scratchleg3
# Result (2026-12-13, tenth session; 23 min on one core next to another run): average.pt (iterations 7-13, hash
# 3bcabc8c) on 50 held-out Swap Goal trials 0.845 / 0.340 (its start 0.805 / 0.340; the chain from nothing: 0.775 ->
# 0.805 -> 0.845, about 0.035 a leg).
# Rebuilt on 2026-12-14 (twelfth session) with --workers 2 on the idle 2-core machine: the same hash 3bcabc8c in 18.5 min,
# kept as scratchleg3_3bcabc8c.pt. Sweep seeds 1-3: 0.865 / 0.890 / 0.948, so the four-seed mean is 0.887 (57348104:
# 0.915): from nothing in about 75 min as measured (34 + 22 + 18.5), 0.028 short of the shipped policy.
base: dropcol_train.yaml  # this recipe, with the keys below changed
seed: 33
init_checkpoint: scratchleg2_71f21c59.pt
init_checkpoint_hash: 71f21c59
