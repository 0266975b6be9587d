# The carry chain (carrychain_train.yaml) with its fitting epochs moved to the last leg (twenty-third session):
#   OMP_NUM_THREADS=1 learn-hil train learn_hil/policies/carrytail_train.yaml --out /work/train_carrytail --workers 2
# Why: within a carried leg one epoch already reaches the leg's loss (carrychain leg 5: first epoch 0.00320, fifth
# 0.00317), while the last leg's epochs are worth about 0.01 of Swap Goal (epochs5_train.yaml against the shipped
# leg). So legs 2-4 fit 2 epochs (tailleg*_train.yaml) and the last leg is the shipped leg with its 10.
# Time (AMD EPYC with AVX-512, 2 cores, --workers 2, nothing else running): 25.6 + 10.2 + 8.0 + 7.4 + 20.2 min,
# 71.5 min from nothing (leg 1 is e361a66e bit for bit, 25.6 min against 18.7 in the twenty-second session: this
# machine ran about 1.35x slower at first). Legs: e361a66e -> dd399e18 -> 64fb6b1a -> 7e1609a6 -> b1b85cb6.
# Result, Swap Goal, 50 trials per sweep seed: seeds 0-7 0.855 / 0.895 / 0.917 / 0.955 / 0.945 / 0.905 / 0.885 / 0.880,
# mean 0.905; seeds 8-15 0.912 / 0.912 / 0.925 / 0.895 / 0.912 / 0.875 / 0.892 / 0.877, mean 0.900; over the 16
# 0.903. Paired by seed: -0.011 against carrychain's cf911843 (standard error 0.006, lower on 9), -0.016 against the
# 10-epoch rebuild 3ea4d7f4 (standard error 0.004), 0.069 below the SBC. Worse: the 2-epoch legs flew worse all along
# and the 10-epoch last leg did not make it up. Not shipped, the weights not kept.
chain:
  - halfleg1_train.yaml
  - tailleg2_train.yaml
  - tailleg3_train.yaml
  - tailleg4_train.yaml
  - default_train.yaml
carry_dataset: true
