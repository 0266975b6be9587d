# The from-scratch chain of scratchchain_train.yaml with half the fitting epochs in every leg (twentieth session):
#   OMP_NUM_THREADS=1 learn-hil train learn_hil/policies/halfchain_train.yaml --out /work/train_halfchain --workers 2
# The fit is 74 % of a leg; epochs5_train.yaml halved the shipped leg's time for about 0.01 of Swap Goal.
# Time (twentieth session, AMD EPYC with AVX-512, 2 cores, --workers 2, nothing else running): 16.3 + 13.8 +
# 13.2 + 12.8 + 12.1 min, 68.3 min from nothing (the 10-epoch chain: about 2.6 h there, estimated).
# Legs: e361a66e -> e4768442 -> 71aa7799 -> 5b692d9a -> 034708c0 (halfchain_034708c0.pt).
chain:
  - halfleg1_train.yaml
  - halfleg2_train.yaml
  - halfleg3_train.yaml
  - halfleg4_train.yaml
  - epochs5_train.yaml
