# Experiment: the from-scratch chain's second leg (scratchmirrorleg2_train.yaml, seed 31) with the soft-fallback
# expert (expert.soft_fallback, see softfb_train.yaml), the second leg of carrysoftall_train.yaml, which starts it
# from its first leg's average (softmirror_train.yaml) instead of the init_checkpoint named here (twenty-eighth
# session).
base: scratchmirrorleg2_train.yaml  # this recipe, with the keys below changed
expert:
  soft_fallback: true
