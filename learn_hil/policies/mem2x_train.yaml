# Experiment: twice the DAgger memory at the same fitting cost. The student's contact-tier error on held-out worlds
# (0.0094) is far above its error beyond 0.3 m (0.0007), and neither more input nor more width lowers it; the rare
# last-centimetre encounters are few per iteration, and max_samples (900k) + the reservoir (200k) keep about four
# iterations of them. Here 1.8M + 400k, fitted 5 epochs instead of 10 (the same number of gradient steps).
# One leg from 57348104, seed 47:
#   learn-hil train learn_hil/policies/mem2x_train.yaml --out /work/train_mem2x
# Result (2026-12-14, 19 min on one core next to the evaluations): average.pt (hash 9622496e), 50 held-out Swap Goal
# trials, sweep seeds 0-3: 0.915 / 0.907 / 0.870 / 0.915, mean 0.902 (57348104: 0.915); its weighted loss is lower
# (0.0030 against 0.0045-0.0050, older states are easier to fit) but it flies no better. Not shipped.
base: dropcol_train.yaml  # this recipe, with the keys below changed
seed: 47
init_checkpoint: dropcol_57348104.pt
init_checkpoint_hash: '57348104'
dagger:
  max_samples: 1800000
  reservoir_samples: 400000
  epochs: 5
