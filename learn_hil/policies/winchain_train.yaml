# Experiment: the from-scratch chain (scratchchain_train.yaml) with a DAgger window of 350k samples instead of 900k in
# every leg (the reservoir stays 200k), all epochs kept: the other way to halve the fit's cost, against
# halfchain_train.yaml (the full window, half the epochs). Twenty-first session:
#   OMP_NUM_THREADS=1 learn-hil train learn_hil/policies/winchain_train.yaml --out /work/train_winchain --workers 2
# Result (AMD EPYC with AVX-512, 2 cores, --workers 2, nothing else running): 67.1 min from nothing (17.5 + 10.0 +
# 13.8 + 12.6 + 13.2), 0315de92 -> 643fe338 -> 339f7ab0 -> b279c332 -> 0c1b83f2 (not kept). Swap Goal, 50 trials per
# sweep seed, seeds 0-7: 0.855 / 0.880 / 0.863 / 0.930 / 0.932 / 0.865 / 0.915 / 0.840, mean 0.885; seeds 8-15: 0.885
# / 0.863 / 0.917 / 0.887 / 0.860 / 0.892 / 0.845 / 0.892, mean 0.880; over the 16: 0.883, -0.012 against halfchain's
# 034708c0 (paired, standard error 0.006, lower on 11), 0.089 below the SBC. The same hour, the same Swap Goal or a
# little less: fitting the newest samples more often does not make up for forgetting the older ones. In the
# warm-started legs 3 and 4 the first iteration's student (10 epochs on one iteration's samples) flew nothing in the
# quick evaluation (0.0) and recovered by the third.
chain:
  - winleg1_train.yaml
  - winleg2_train.yaml
  - winleg3_train.yaml
  - winleg4_train.yaml
  - winleg5_train.yaml
