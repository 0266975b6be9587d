# Experiment: the from-scratch chain with mirrored fitting samples, leg 2: one leg of the shipped recipe with
# dagger.mirror (seed 31, paired with scratchleg2_train.yaml) from scratchmirror's average
# (scratchmirror_56689625.pt, recipe scratchmirror_train.yaml):
#   learn-hil train learn_hil/policies/scratchmirrorleg2_train.yaml --out /work/train_scratchmirrorleg2
# Result (2026-12-14, thirteenth session; 18.4 min with --workers 2 on the idle machine): average.pt (iterations 7-13,
# hash 1d734f6b, kept as scratchmirrorleg2_1d734f6b.pt). 50 held-out Swap Goal trials, sweep seeds 0-3:
# 0.838 / 0.905 / 0.905 / 0.943, mean 0.898, 44 min from nothing (25.8 + 18.4). Without the mirror the chain's
# second leg (scratchleg2, 71f21c59) flew 0.805 on seed 0 and its third (scratchleg3, 3bcabc8c, about 75 min from
# nothing) a mean of 0.887; the shipped 57348104: 0.915.
# Rebuilt from this recipe (--workers 2, 18.9 min): the same hash at every iteration and average.pt 1d734f6b, bit for
# bit, so the mirror's coin flips are reproducible.
base: dropcol_train.yaml  # this recipe, with the keys below changed
seed: 31
init_checkpoint: scratchmirror_56689625.pt
init_checkpoint_hash: '56689625'
dagger:
  mirror: true
