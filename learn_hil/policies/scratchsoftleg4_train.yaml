# The recipe of 064b13d5 (scratchsoftleg4_064b13d5.pt; named default_train.yaml while it was the shipped default,
# 2026-12-20, sixteenth to seventeenth session): the fourth leg of the from-scratch mirrored chain
# (scratchchain_train.yaml: scratchmirror_train.yaml -> scratchmirrorleg2_train.yaml -> scratchsoftleg3_train.yaml
# -> this file -> default_train.yaml), from its third leg f39b431f (scratchsoftleg3_f39b431f.pt) with the expert's
# soft fallback and a new seed:
#   learn-hil train learn_hil/policies/scratchsoftleg4_train.yaml --out /work/train_scratchsoftleg4
# Seed 55; the weights of iterations 7-13 are averaged into average.pt. 14 iterations, 83 min on one
# core beside evaluations on the fifteenth session's slow machine (about 21 min expected on the thirteenth's).
# 50 held-out Swap Goal trials, sweep seeds 0-7: 0.897 / 0.935 / 0.910 / 0.938 / 0.938 / 0.905 / 0.915 / 0.917,
# mean 0.919 (the previous default 57348104, dropcol_train.yaml: 0.915; paired +0.005, standard error 0.005, level;
# the SBC 0.977). Straight Line sweep seeds 0 / 1: 0.998 / 0.980 both (57348104: 0.988 / 0.900, 0.993 / 0.940).
# Hover (hover.yaml, max error over the last 3 s, seeds 0 / 1): 0.015 / 0.016 m (57348104: 0.043 / 0.042 m).
base: scratchsoftleg3_train.yaml  # this recipe, with the keys below changed
seed: 55
init_checkpoint: scratchsoftleg3_f39b431f.pt
init_checkpoint_hash: f39b431f
