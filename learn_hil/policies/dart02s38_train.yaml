# Experiment: dart02_train.yaml (one leg of the shipped recipe with DART action noise 0.02 from 57348104, seed 34)
# with seed 38 (a third seed), to tell the recipe's gain from the seed's:
#   learn-hil train learn_hil/policies/dart02s38_train.yaml --out /work/train_dart02s38
base: default_train.yaml  # this recipe, with the keys below changed
seed: 38
init_checkpoint: default.pt
init_checkpoint_hash: '57348104'
dagger:
  action_noise: 0.02
  action_noise_hold_s: 0.1
