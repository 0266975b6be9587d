# Experiment: the from-scratch mirrored chain's third leg (scratchmirrorleg3_train.yaml, same seed 33 and warm start
# 1d734f6b) with the expert's last-resort labels a function of the state (expert.soft_fallback, see
# softfb_train.yaml):
#   learn-hil train learn_hil/policies/scratchsoftleg3_train.yaml --out /work/train_scratchsoftleg3
# Result (2026-12-19, fourteenth session; 93.6 min on one core next to another run, on a machine about 4x slower than
# the thirteenth session's): average.pt (iterations 7-13, hash f39b431f, kept as scratchsoftleg3_f39b431f.pt for its seeds 3-7). 50 held-out Swap Goal trials:
# sweep seeds 0 / 1 / 2: 0.890 / 0.913 / 0.905, mean 0.902 (eaba7638, the same leg without it: 0.902 / 0.880 / 0.875). Level within a
# standard error (0.023). Sweep seeds 3-7 (fifteenth session): 0.950 / 0.917 / 0.887 / 0.927 / 0.897; over seeds 0-7
# 0.911 against the shipped 57348104's 0.915 (paired difference -0.004, standard error 0.006) and eaba7638's 0.900:
# level with the shipped policy, so it is now the third leg of scratchchain_train.yaml.
base: scratchmirrorleg3_train.yaml  # this recipe, with the keys below changed
expert:
  soft_fallback: true
