# Experiment: the shipped recipe once more from the shipped policy (dropcol2s26_train.yaml: default.pt 57348104, seed 26)
# with an L2 weight decay of 0.0001 in the fitting (dagger.weight_decay; Adam, coupled; 0 in every recipe so far). The
# H = 64 legs (widen64s28/29) fit their datasets better but fly no better and do not predict fresh states better, so
# the limit looks like generalisation, not capacity:
#   learn-hil train learn_hil/policies/wd1e4_train.yaml --out /work/train_wd1e4
# Result (2026-12-13, ninth session): stopped after 4 iterations. The decay wrecks the warm start: the in-run
# Swap Goal selection score fell to 0.12-0.29 (the same leg without decay, dropcol2s26: 0.58-0.83 over its first
# iterations) and the weighted fit loss rose (iteration 0: 0.0036 / 0.0031 against 0.0026 / 0.0018). Not shipped.
base: dropcol2s26_train.yaml  # this recipe, with the keys below changed
dagger:
  weight_decay: 0.0001
