# The carry chain (carrychain_train.yaml) with every leg's full epochs, the from-scratch chain's recipes
# (scratchchain_train.yaml: leg 1 at 6 epochs, legs 2-5 at 10) with the DAgger dataset carried from leg to leg
# (twenty-seventh session):
#   OMP_NUM_THREADS=1 learn-hil train learn_hil/policies/carryfull_train.yaml --out /work/train_carryfull --workers 2
# Why: carrying the dataset bought +0.019 at half epochs (cf911843 against 034708c0), and halving the epochs cost about
# 0.03 over five legs; the fit kernel (learn_hil/native/actor_fit.c) makes the full epochs affordable.
# Time (AMD EPYC with AVX-512, 2 cores, --workers 2 --no-eval, nothing else running): 14.1 + 13.9 + 12.7 + 12.7 +
# 12.9 = 66.4 min from nothing (the fit 44.3 min, the rollouts 33.6 worker-minutes; the machine ran rollouts at about
# the twenty-second session's pace, leg 1's expert-only first iteration at 40,700 drone-steps a second). Legs
# 2121f49d -> 1b117a3e -> 045aa35e -> fd81167f -> aab2d91e (carryfull_aab2d91e.pt), each later leg starting with
# 1.00-1.09 M carried samples.
# Result, Swap Goal, 50 trials per sweep seed: seeds 0-7 0.905 / 0.905 / 0.915 / 0.960 / 0.945 / 0.948 / 0.925 /
# 0.930, mean 0.929; seeds 8-15 0.958 / 0.935 / 0.955 / 0.945 / 0.948 / 0.945 / 0.887 / 0.915, mean 0.936; over the
# 16 0.933. Paired by seed: +0.002 against the shipped 80809408 (standard error 0.005, lower on 8), +0.019 against
# the half-epoch carry chain's cf911843 (standard error 0.007, lower on 3), +0.014 against the 10-epoch rebuild
# 3ea4d7f4, 0.039 below the SBC (standard error 0.006): inside issue 8's 0.05. Straight Line seeds 0 and 1: 0.998 /
# 0.980 each; hover 0.016 / 0.016 m; the bilateral swap in sim 0.417 (80809408: 0.125).
# Not shipped: the gap test's 0.2 m gap passes 9 of 20 (the 11 others hit a cylinder), where 80809408 passes 20 of
# 20 with the same code; 0.6-0.3 m 20 of 20 (default_eval.md).
# Its average is the warm start of the shipped policy's leg, carryfullleg6_train.yaml (4e53e8a3, every gap 20 of 20).
chain:
  - scratchmirror_train.yaml
  - scratchmirrorleg2_train.yaml
  - scratchsoftleg3_train.yaml
  - scratchsoftleg4_train.yaml
  - default_train.yaml
carry_dataset: true
