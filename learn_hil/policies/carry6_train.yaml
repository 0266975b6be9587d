# The carry chain (carrychain_train.yaml) with its legs 2-5 fitting 6 epochs an iteration instead of 5
# (epochs6leg2-5_train.yaml), trained without the per-iteration quick evaluation (twenty-fourth session):
#   OMP_NUM_THREADS=1 learn-hil train learn_hil/policies/carry6_train.yaml --out /work/train_carry6 --workers 2 --no-eval
# Why: quality has followed the gradient steps in every leg (carrytail_train.yaml: fewer in the middle legs, worse),
# and --no-eval gives the same weights (the evaluation draws from its own seed) while saving the quick evaluation's
# 6-7 s of every 50-55 s iteration, about 9 min of the carry chain's 72: that buys the sixth epoch.
chain:
  - halfleg1_train.yaml
  - epochs6leg2_train.yaml
  - epochs6leg3_train.yaml
  - epochs6leg4_train.yaml
  - epochs6leg5_train.yaml
carry_dataset: true
