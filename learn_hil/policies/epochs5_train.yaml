# The shipped leg (default_train.yaml) with half its fitting epochs, 5 instead of 10 an iteration: the fit is 74 % of
# a leg, so this is the lever on the hour of issue 8 (nineteenth session):
#   learn-hil train learn_hil/policies/epochs5_train.yaml --out /work/train_epochs5 --workers 2
# Result: 14.4 min on the nineteenth session's machine, nothing else running (the 10-epoch leg: 27.9 min), average
# e6015943. Swap Goal, 50 trials per sweep seed 0-7: 0.887 / 0.897 / 0.917 / 0.938 / 0.953 / 0.877 / 0.932 / 0.895,
# mean 0.912; paired with the 10-epoch rebuild 3ea4d7f4 (same code and machine, 0.919) -0.007, standard error 0.006
# (lower on 6); with the shipped 80809408 (0.935) -0.023. Nearly level for half the time; not run as a whole chain.
base: default_train.yaml  # this recipe, with the keys below changed
dagger:
  epochs: 5
