# Experiment: the 8ecaca8f recipe (clip10_train.yaml, same seed 13) with the weights averaged over every fitting
# epoch of iterations 7-13 (dagger.average_epochs: 70 snapshots, out/epochs/) instead of each iteration's last:
#   learn-hil train learn_hil/policies/swa_train.yaml --out /work/train_swa
# Its iterations are bit for bit those of the shipped run (same hashes); only average.pt differs.
# Result (2026-12-13, 27 min on one core), 50 held-out trials: Swap Goal 0.728 (sweep seed 0) / 0.677 (seed 1),
# Straight Line 0.968 / 0.800; the shipped iteration average 8ecaca8f: 0.703 / 0.700 and 0.975 / 0.820.
# The same on average over the two sweep seeds, worse on Straight Line. A second training seed (17): the epoch
# average 0.660, that run's iteration average 0.693 (Swap Goal, sweep seed 0) - not shipped.
base: clip10_train.yaml  # this recipe, with the keys below changed
dagger:
  average_epochs: true
