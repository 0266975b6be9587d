# Experiment: a leg of the radio-view recipe from the shipped default.pt (1b468d4a) with the near-contact samples
# weighted up (contact tier 10 -> 30, proximity tier 2 -> 4): the student's Swap Goal failures are contacts, seed 24:
#   learn-hil train learn_hil/policies/contactw_train.yaml --out /work/train_contactw
# Result (2026-12-13, eighth session, 34 min on one core next to two other runs): average.pt (iterations 7-13, hash
# 86f16653) on 50 held-out Swap Goal trials 0.870 / 0.460, its in-run best dagger_012 0.890 / 0.500 (warm start
# 1b468d4a: 0.890 / 0.520); not shipped.
base: rvleg_train.yaml  # this recipe, with the keys below changed
seed: 24
init_checkpoint: rvleg2s20_1b468d4a.pt
init_checkpoint_hash: 1b468d4a
dagger:
  contact_weight: 30.0
  proximity_weight: 4.0
