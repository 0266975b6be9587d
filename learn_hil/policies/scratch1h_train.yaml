# Experiment: how far does one hour on this 2-core machine get FROM SCRATCH with today's recipe? The shipped recipe
# (dropcol_train.yaml: the radio-view expert of class-K gain 1.0 that keeps 8 cm from obstacles, the 0.5 s collision
# window) with no warm start: iteration 0 flown by the expert alone, then the expert's share decays to 5 %, the
# learning rate 3e-3 -> 1e-4 over 26 iterations of 6 epochs, the last 8 averaged; seed 30:
#   learn-hil train learn_hil/policies/scratch1h_train.yaml --out /work/train_scratch1h
# Result (2026-12-13, ninth session; 34 min, 26 iterations, the 2 cores to itself): best.pt = iteration 25 (hash
# 4834b8c8) on 50 held-out trials: Straight Line 0.988 / 0.900, Swap Goal 0.795 / 0.220 (sweep seed 1: 0.825 /
# 0.380), hover 0.016-0.019 m. (This first run ended in an error when it came to average iterations 18-25: from
# scratch the observation normalisation kept moving. It is now frozen from dagger.average_from on; the rerun
# with the fix flies iterations 0-17 bit for bit the same.)
# Rerun with the fix (34 min): iterations 0-17 the same hashes (dagger_017 af6d2f16); average.pt (iterations 18-25,
# hash d8b03f97): Straight Line 0.993 / 0.940, Swap Goal 0.775 / 0.180 (sweep seed 1: 0.835 / 0.440), hover
# 0.022-0.026 m. So in about half an hour from scratch: Straight Line above every goal, Swap Goal about the 0.80
# goal (0.775-0.835 over two runs and two sweep seeds), short of the shipped 0.905.
base: dropcol_train.yaml  # this recipe, with the keys below changed
seed: 30
init_checkpoint: null
init_checkpoint_hash: null
dagger:
  iterations: 26
  beta0: 1.0
  beta_decay: 0.75
  epochs: 6
  lr: 0.003
  lr_final: 0.0001
  average_from: 18
