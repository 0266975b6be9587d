# Experiment: the from-scratch hour (scratch1h_train.yaml, seed 30) with left-right mirrored fitting samples
# (dagger.mirror): from nothing the student is short of data, and the mirror doubles the distinct encounters.
# Paired with scratch1h (same seed, same flights until the students differ):
#   learn-hil train learn_hil/policies/scratchmirror_train.yaml --out /work/train_scratchmirror
# Result (2026-12-14, thirteenth session; 25.8 min with --workers 2, two evaluations beside it for its first 4 min):
# average.pt (iterations 18-25, hash 56689625, kept as scratchmirror_56689625.pt). 50 held-out Swap Goal trials,
# sweep seeds 0-3: 0.823 / 0.855 / 0.880 / 0.907, mean 0.866, against scratch1h's average d8b03f97 (same seed and
# recipe, no mirror) 0.775 / 0.835 / 0.843 / 0.858, mean 0.828: better on every seed (+0.02 to +0.05). From nothing
# the student is short of encounters and the mirror supplies them; from the shipped policy (mirror_train.yaml) it
# does not help.
base: scratch1h_train.yaml  # this recipe, with the keys below changed
dagger:
  mirror: true
