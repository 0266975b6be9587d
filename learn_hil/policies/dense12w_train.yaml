# Experiment: dense12_train.yaml (every control step's state stored within the contact radii) with the contact tier's
# extra weight cut from 10 to 1.33, so the tier keeps its share of the loss (three times the samples at a third of
# the weight: 3 x (1 + 2 + 1.33) = 1 + 2 + 10) and only its diversity grows. Seed 40, from 57348104:
#   learn-hil train learn_hil/policies/dense12w_train.yaml --out /work/train_dense12w
# Result (2026-12-13, 23 min on one core next to dense12): average.pt (hash 469b298f), Swap Goal sweep seeds 0-3:
# 0.870 / 0.900 / 0.873 / 0.900, mean 0.886 (57348104: 0.915).
base: dense12_train.yaml  # this recipe, with the keys below changed
dagger:
  contact_weight: 1.33
