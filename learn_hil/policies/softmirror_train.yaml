# Experiment: the from-scratch chain's first leg (scratchmirror_train.yaml, seed 30) with the soft-fallback expert
# (expert.soft_fallback, see softfb_train.yaml), the first leg of carrysoftall_train.yaml (twenty-eighth session):
#   learn-hil train learn_hil/policies/softmirror_train.yaml --out /work/train_softmirror
base: scratchmirror_train.yaml  # this recipe, with the keys below changed
expert:
  soft_fallback: true
