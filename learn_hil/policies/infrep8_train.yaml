# Experiment: infrep3_train.yaml with those samples stored eight times; seed 44:
#   learn-hil train learn_hil/policies/infrep8_train.yaml --out /work/train_infrep8
base: infrep3_train.yaml  # this recipe, with the keys below changed
seed: 44
dagger:
  infeasible_repeat: 8
