# Experiment: leave out the samples whose label comes from an infeasible expert QP (dagger.drop_infeasible). Measured
# on 3 batches flown by 57348104 (beta 0.05; 2026-12-13, eleventh session): 0.8 % of the samples are labelled by an
# infeasible QP (the neighbor rows relaxed, or the last safe acceleration held), 5.9 % of those in the contact tier,
# and the student's squared error on them is 0.040 against 0.0013 elsewhere: 18 % of all its error, 30 % of the
# contact tier's. Those labels are not the expert's safe action at that state (the held one is a memory the
# observation does not carry). One leg of the shipped recipe from 57348104, seed 41:
#   learn-hil train learn_hil/policies/dropinf_train.yaml --out /work/train_dropinf
base: default_train.yaml  # this recipe, with the keys below changed
seed: 41
init_checkpoint: default.pt
init_checkpoint_hash: '57348104'
dagger:
  drop_infeasible: true
