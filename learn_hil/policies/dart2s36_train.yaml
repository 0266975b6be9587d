# Experiment: a second leg of dart02_train.yaml (the shipped recipe with DART action noise 0.02) from its result
# c2957358 (dart02_c2957358.pt), seed 36: does the noise keep the chain climbing where plain legs levelled off?
#   learn-hil train learn_hil/policies/dart2s36_train.yaml --out /work/train_dart2s36
# Result (2026-12-13, tenth session; 31 min on one core next to other runs): average.pt (iterations 7-13, hash
# 8662cf5c) on 50 held-out Swap Goal trials, sweep seeds 0-3: 0.870 / 0.895 / 0.873 / 0.927 (mean 0.891; its start
# c2957358 0.920, 57348104 0.915): the noise does not keep the chain climbing.
base: dart02_train.yaml  # this recipe, with the keys below changed
seed: 36
init_checkpoint: dart02_c2957358.pt
init_checkpoint_hash: c2957358
