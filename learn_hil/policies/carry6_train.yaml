# The carry chain (carrychain_train.yaml) with its legs 2-5 fitting 6 epochs an iteration instead of 5
# (epochs6leg2-5_train.yaml), trained without the per-iteration quick evaluation (twenty-fourth session):
#   OMP_NUM_THREADS=1 learn-hil train learn_hil/policies/carry6_train.yaml --out /work/train_carry6 --workers 2 --no-eval
# Why: quality has followed the gradient steps in every leg (carrytail_train.yaml: fewer in the middle legs, worse),
# and --no-eval gives the same weights (the evaluation draws from its own seed) while saving the quick evaluation
# (eval_s in curves.csv: 6-9 s of every 50-78 s iteration in legs 2-5, 8-16 s in leg 1; 13.5 of the resumed carry
# chain's 90 min): that was to buy the sixth epoch.
# Result (AMD EPYC with AVX-512, 2 cores, --workers 2, nothing else running): leg 1 kept from carryopt_train.yaml's
# run (e361a66e bit for bit, 22.5 min with the quick evaluation, 18.9 min without it), then 14.0 + 14.4 + 13.4 + 15.2
# min: about 76 min from nothing without the evaluation, so the sixth epoch cost more than the evaluation saved on
# this machine today. Legs: e361a66e -> 98eb13f5 -> 3766b235 -> 254a5785 -> 546d18ce, each later leg starting with
# 1.03-1.08 M carried samples. Swap Goal, 50 trials per sweep seed: seeds 0-7 0.858 / 0.880 / 0.912 / 0.943 / 0.917 /
# 0.902 / 0.943 / 0.887, mean 0.905; seeds 8-15 0.922 / 0.932 / 0.938 / 0.912 / 0.875 / 0.860 / 0.877 / 0.865, mean
# 0.898; over the 16 0.902. Paired by seed: -0.012 against cf911843 (standard error 0.006, lower on 9), -0.001
# against b1b85cb6, -0.017 against the 10-epoch rebuild 3ea4d7f4 (standard error 0.005, lower on 14), -0.029 against
# the shipped 80809408, 0.070 below the SBC. Straight Line seed 0: 0.998 / 0.980. Not better: within the spread of
# draws (about 0.015), so a sixth epoch in the middle legs does not buy what the 10-epoch legs do. Not kept.
chain:
  - halfleg1_train.yaml
  - epochs6leg2_train.yaml
  - epochs6leg3_train.yaml
  - epochs6leg4_train.yaml
  - epochs6leg5_train.yaml
carry_dataset: true
