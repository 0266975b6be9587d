# Experiment: leave out the samples whose label comes from an infeasible expert QP (dagger.drop_infeasible). Measured
# on 3 batches flown by 57348104 (beta 0.05; 2026-12-13, eleventh session): 0.8 % of the samples are labelled by an
# infeasible QP (the neighbor rows relaxed, or the last safe acceleration held), 5.9 % of those in the contact tier,
# and the student's squared error on them is 0.040 against 0.0013 elsewhere: 18 % of all its error, 30 % of the
# contact tier's. Those labels are not the expert's safe action at that state (the held one is a memory the
# observation does not carry). One leg of the shipped recipe from 57348104, seed 41:
#   learn-hil train learn_hil/policies/dropinf_train.yaml --out /work/train_dropinf
# Result (2026-12-14, 23 min on one core next to dropinfs42): average.pt (hash cd4a5d30), 50 held-out Swap Goal
# trials, sweep seeds 0-3: 0.820 / 0.848 / 0.825 / 0.902, mean 0.849 (57348104: 0.915); obstacle contacts 13-15 %
# of the quads on seeds 0-2 (57348104 on seed 0: 7.5 %). Worse: those labels are where it learns to push off.
base: dropcol_train.yaml  # this recipe, with the keys below changed
seed: 41
init_checkpoint: dropcol_57348104.pt
init_checkpoint_hash: '57348104'
dagger:
  drop_infeasible: true
