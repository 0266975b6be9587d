# The from-scratch chain of scratchchain_train.yaml with half the fitting epochs in every leg (twentieth session):
#   OMP_NUM_THREADS=1 learn-hil train learn_hil/policies/halfchain_train.yaml --out /work/train_halfchain --workers 2
# The fit is 74 % of a leg; epochs5_train.yaml halved the shipped leg's time for about 0.01 of Swap Goal.
chain:
  - halfleg1_train.yaml
  - halfleg2_train.yaml
  - halfleg3_train.yaml
  - halfleg4_train.yaml
  - epochs5_train.yaml
