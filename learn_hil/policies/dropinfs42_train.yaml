# Experiment: dropinf_train.yaml with seed 42 (a second draw of the same leg):
#   learn-hil train learn_hil/policies/dropinfs42_train.yaml --out /work/train_dropinfs42
base: dropinf_train.yaml  # this recipe, with the keys below changed
seed: 42
