# Experiment: infrep3_train.yaml with those samples stored eight times; seed 44:
#   learn-hil train learn_hil/policies/infrep8_train.yaml --out /work/train_infrep8
# Result (2026-12-14, 25 min on one core next to the other): average.pt (hash 9ba0afab), 50 held-out Swap Goal
# trials, sweep seeds 0-3: 0.865 / 0.868 / 0.882 / 0.922, mean 0.884 (57348104: 0.915): worse,
# more quad-quad contacts (5-10 %).
base: infrep3_train.yaml  # this recipe, with the keys below changed
seed: 44
dagger:
  infeasible_repeat: 8
