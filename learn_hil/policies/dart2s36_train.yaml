# Experiment: a second leg of dart02_train.yaml (the shipped recipe with DART action noise 0.02) from its result
# c2957358 (dart02_c2957358.pt), seed 36: does the noise keep the chain climbing where plain legs levelled off?
#   learn-hil train learn_hil/policies/dart2s36_train.yaml --out /work/train_dart2s36
base: dart02_train.yaml  # this recipe, with the keys below changed
seed: 36
init_checkpoint: dart02_c2957358.pt
init_checkpoint_hash: c2957358
