# The shipped leg (default_train.yaml) with half its fitting epochs, 5 instead of 10 an iteration: the fit is 74 % of
# a leg, so this is the lever on the hour of issue 8 (nineteenth session):
#   learn-hil train learn_hil/policies/epochs5_train.yaml --out /work/train_epochs5 --workers 2
# Result: 14.4 min on the nineteenth session's machine, nothing else running (the 10-epoch leg: 27.9 min), average
# e6015943. Swap Goal, 50 trials per sweep seed 0-7: 0.887 / 0.897 / 0.917 / 0.938 / 0.953 / 0.877 / 0.932 / 0.895,
# mean 0.912; paired with the 10-epoch rebuild 3ea4d7f4 (same code and machine, 0.919) -0.007, standard error 0.006
# (lower on 6); with the shipped 80809408 (0.935) -0.023. Unused sweep seeds 8-15: 0.910 / 0.915 / 0.925 / 0.902 /
# 0.930 / 0.882 / 0.868 / 0.917, mean 0.906 (3ea4d7f4 0.919). Over the 16 seeds 0.909: -0.010 against 3ea4d7f4
# (standard error 0.005), 0.062 below the SBC. Half the time for about 0.01 of Swap Goal.
# As the last leg of halfchain_train.yaml (every leg at half its epochs, 68.3 min from nothing) it ends at 034708c0,
# Swap Goal 0.894 over seeds 0-15, 0.077 below the SBC: the cost compounds over the legs (twentieth session).
base: default_train.yaml  # this recipe, with the keys below changed
dagger:
  epochs: 5
