# Experiment: the from-scratch mirrored chain's third leg (scratchmirrorleg3_train.yaml, same seed 33 and warm start
# 1d734f6b) with the expert's last-resort labels a function of the state (expert.soft_fallback, see
# softfb_train.yaml):
#   learn-hil train learn_hil/policies/scratchsoftleg3_train.yaml --out /work/train_scratchsoftleg3
base: scratchmirrorleg3_train.yaml  # this recipe, with the keys below changed
expert:
  soft_fallback: true
