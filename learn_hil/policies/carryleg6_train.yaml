# The carry chain (carrychain_train.yaml) with a sixth leg, the shipped leg with 5 fitting epochs once more with a
# new seed (halfleg6_train.yaml), also starting with the samples the fifth leg ended with (twenty-fifth session):
#   OMP_NUM_THREADS=1 learn-hil train learn_hil/policies/carryleg6_train.yaml --out DIR --workers 2 --no-eval
# Run here as the carry chain's legs 1-5 kept (/work/train_carrychain2, cf911843) and `--resume`, which trains only
# the new leg, bit for bit as in one go.
# Result (AMD EPYC with AVX-512, 2 cores, --workers 2, --no-eval, nothing else running): leg 6 in 11.9 min, average
# d19673a8. Swap Goal, 50 trials per sweep seed: seeds 0-7 0.868 / 0.930 / 0.900 / 0.950 / 0.958 / 0.920 / 0.902 /
# 0.885 (mean 0.914), seeds 8-15 0.930 / 0.917 / 0.915 / 0.920 / 0.920 / 0.907 / 0.880 / 0.900 (0.911); over the 16
# 0.913: level with cf911843 (paired -0.001, standard error 0.005), -0.006 against 3ea4d7f4, 0.059 below the SBC.
# With the attention kernel in the fit (the twenty-fifth session's code, other rounding: another draw) the same command gives 763d5451
# in 12.0 min, 0.909 (-0.004 against d19673a8, standard error 0.006); with the kernel also in the rollouts (a first
# version) e3c8bae8, 0.900. A sixth leg does not buy what the 10-epoch legs do. Not shipped.
chain:
  - halfleg1_train.yaml
  - halfleg2_train.yaml
  - halfleg3_train.yaml
  - halfleg4_train.yaml
  - epochs5_train.yaml
  - halfleg6_train.yaml
carry_dataset: true
