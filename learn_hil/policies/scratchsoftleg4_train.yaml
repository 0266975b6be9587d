# Experiment: a fourth leg of the from-scratch mirrored chain, from its soft-fallback third leg (f39b431f), with the
# soft fallback again and a new seed:
#   learn-hil train learn_hil/policies/scratchsoftleg4_train.yaml --out /work/train_scratchsoftleg4
# Result (2026-12-19, fifteenth session; 83 min on one core beside evaluations, on the slow machine): average.pt
# (iterations 7-13, hash 064b13d5, kept as scratchsoftleg4_064b13d5.pt). 50 held-out Swap Goal trials, sweep seeds
# 0-7: 0.897 / 0.935 / 0.910 / 0.938 / 0.938 / 0.905 / 0.915 / 0.917, mean 0.919 (57348104: 0.915; paired +0.005,
# standard error 0.005, higher on 3 seeds, lower on 4): level, not shipped. Hover (hover.yaml, max error over the
# last 3 s, seeds 0 / 1): 0.015 / 0.016 m (57348104: 0.043 / 0.042 m).
base: scratchsoftleg3_train.yaml  # this recipe, with the keys below changed
seed: 55
init_checkpoint: scratchsoftleg3_f39b431f.pt
init_checkpoint_hash: f39b431f
