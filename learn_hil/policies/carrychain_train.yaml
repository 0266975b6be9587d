# The half chain (halfchain_train.yaml) with every later leg starting with the DAgger dataset the leg before it ended
# with (carry_dataset), not with nothing (twenty-second session):
#   OMP_NUM_THREADS=1 learn-hil train learn_hil/policies/carrychain_train.yaml --out /work/train_carrychain --workers 2
# Why: every warm-started leg of every chain dipped in its first iterations, fitted on only its own first samples (the
# half chain's leg 2: 0.71 / 0.52 / 0.69 / 0.52 in the quick evaluation over its first four iterations). A third of
# the learning rate did not remove the dip (lowlr2_train.yaml).
# Time (AMD EPYC with AVX-512, 2 cores, --workers 2, nothing else running): 18.7 + 12.2 + 12.7 + 13.5 + 14.7 min,
# 71.9 min from nothing (the half chain: 68.3; leg 1 here is its leg 1 bit for bit, e361a66e, in 18.7 min against
# 16.3, so this machine ran slower today). Legs: e361a66e -> 3e0c1c80 -> c26167df -> 500f292c -> cf911843
# (carrychain_cf911843.pt), each later leg starting with 1.00-1.09 M carried samples.
# The dip: the mean quick evaluation over legs 2-5's first four iterations 0.79 / 0.70 / 0.79 / 0.82 (the half chain
# 0.61 / 0.64 / 0.61 / 0.78), the on-policy loss of iteration 1 0.0016-0.0023 (the half chain 0.0032-0.0173).
# Result, Swap Goal, 50 trials per sweep seed: seeds 0-7 0.890 / 0.925 / 0.907 / 0.938 / 0.932 / 0.932 / 0.935 / 0.868,
# mean 0.916; seeds 8-15 0.922 / 0.927 / 0.912 / 0.925 / 0.912 / 0.863 / 0.910 / 0.910, mean 0.910; over the 16
# 0.913. Paired by seed: +0.019 against the half chain's 034708c0 (standard error 0.006, lower on 3), -0.006 against
# the 10-epoch rebuild 3ea4d7f4 (2.6 h, estimated; standard error 0.005), -0.017 against the shipped 80809408
# (standard error 0.006), 0.058 below the SBC. Straight Line seed 0: 0.998 / 0.980.
# With the fit kernel (learn_hil/native/actor_fit.c, twenty-sixth session, --no-eval): 63.6 min (15.2 + 7.9 + 11.7 +
# 15.9 + 12.9; the fit 32.9 min against 53.8, the rollouts slower with the machine that hour), 6e17b872 -> 5ca78846 ->
# 977276ae -> ea10b07a -> a1d36c81, which flies Swap Goal 0.886 over sweep seeds 0-15 (0.876 / 0.895): -0.027 against
# cf911843 (standard error 0.006, lower on 14); a leg with the kernel flies as torch's do, so likely a draw
# (default_eval.md).
chain:
  - halfleg1_train.yaml
  - halfleg2_train.yaml
  - halfleg3_train.yaml
  - halfleg4_train.yaml
  - epochs5_train.yaml
carry_dataset: true
