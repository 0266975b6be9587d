# The recipe of the shipped policy learn_hil/policies/default.pt (hash 372de924, shipped 2026-12-25, thirty-fourth
# session): the previous default 4e53e8a3 once more through its leg's recipe with head-on traffic in the mix:
# circle-swap worlds (8 drones to the antipodal points of a circle, each facing its line of travel, through a random
# field), so that the heading-frame policy flies the swap missions:
#   learn-hil train learn_hil/policies/headon_train.yaml --out /work/runs/headon
# Result (--workers 2 --no-eval, 7.5 min beside a test run; 11.4 min beside another training, the same bits):
# average.pt (iterations 7-13, hash 372de924) -> default.pt. Bilateral swap 0.883 (30 trials; 4e53e8a3 0.017),
# Swap Goal 0.938 over sweep seeds 0-15 (-0.008 against 4e53e8a3, standard error 0.005), the gap test 1.00 at every
# gap (default_eval.md).
base: carryfullleg6_train.yaml
seed: 61
init_checkpoint: carryfullleg6_4e53e8a3.pt
init_checkpoint_hash: 4e53e8a3
scenarios:
  weights: {straight-line: 0.25, swap-goal: 0.4, circle-swap: 0.25, hover: 0.1}
