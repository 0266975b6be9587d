# Candidate, second leg of the every-heading chain: heading_train.yaml (728f1700 continued on
# every heading; its iteration 7 = heading1_bdfda101.pt) continued for 24 more iterations:
#   learn-hil train learn_hil/policies/heading2_train.yaml --out /work/train_heading2
# Result (2026-12-13): best.pt = iteration 18; 50 held-out +x trials: Straight Line 0.645, Swap Goal 0.422
# (shipped 0.943, 0.598); bilateral swap (30 trials) 0.500 (shipped 0.350) - every heading costs the +x
# benchmark at this length; not shipped.
base: heading_train.yaml  # this recipe, with the keys below changed
seed: 8
init_checkpoint: heading1_bdfda101.pt
init_checkpoint_hash: bdfda101
dagger:
  iterations: 24
  beta0: 0.1
  lr: 0.0002
  lr_final: 0.00005
evaluation:
  every: 2
