# Experiment: dropinf_train.yaml with seed 42 (a second draw of the same leg):
#   learn-hil train learn_hil/policies/dropinfs42_train.yaml --out /work/train_dropinfs42
# Result (2026-12-14): average.pt (hash 16e919bd), Swap Goal sweep seeds 0-3: 0.828 / 0.863 / 0.843 / 0.905, mean
# 0.860 (57348104: 0.915); obstacle contacts 13-14.5 % on seeds 0-2.
base: dropinf_train.yaml  # this recipe, with the keys below changed
seed: 42
