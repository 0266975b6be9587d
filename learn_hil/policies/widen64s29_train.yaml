# Experiment: the shipped recipe (dropcol_train.yaml) at width H = 64, from the shipped policy widened without changing
# what it computes (widen64_477ffb22.pt = `learn-hil policy widen learn_hil/policies/dropcol_57348104.pt --hidden 64 --seed 0`,
# hash 477ffb22, from 57348104; see learn_hil/policy/widen.py), seed 29: does more room let the student fit the
# expert better than the H = 32 legs, which have levelled off near 0.89-0.91 on Swap Goal?
#   learn-hil train learn_hil/policies/widen64s29_train.yaml --out /work/train_w64s29
# Result (2026-12-13, ninth session, 30 min on one core, two runs sharing the 2 cores): average.pt (iterations 7-13,
# hash 7d7c2547) on 50 held-out Swap Goal trials 0.882 / 0.560 (sweep seed 1: 0.910 / 0.640); its start 57348104: 0.905 / 0.580
# (seed 1: 0.922 / 0.620). The H = 32 legs from the same start: 0.890 / 0.887 (dropcol2s26/27). Its weighted fit loss on
# the dataset (iterations 7-13) is 0.0025-0.0029 against 0.0028-0.0034 at H = 32, but the loss on each
# iteration's fresh states before the fit (unweighted) is no lower (0.0016-0.0018 against 0.0014-0.0016): more room fits
# the data, not the states the student meets next. And H = 64 costs 116,094 instructions a step on the
# Cortex-M4 (0.7-1.4 ms inside the 1 ms stabilizer tick it runs in). Not shipped.
base: dropcol_train.yaml  # this recipe, with the keys below changed
seed: 29
hidden: 64
init_checkpoint: widen64_477ffb22.pt
init_checkpoint_hash: 477ffb22
