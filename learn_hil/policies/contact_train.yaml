# Continuation of the previous default (728f1700, round3_728f1700.pt): capped tracking pull in the expert (1.0 m,
# SBCConfig.max_tracking_error_m) plus a contact tier of loss weight x11 (dagger.contact_weight) on the
# last centimetres (ToF < 0.12 m, neighbor < 0.15 m), where the shipped student pushes away ~5x weaker
# on average than the expert (it creeps sideways into obstacles its side sensors see):
#   learn-hil train learn_hil/policies/contact_train.yaml --out /work/train_contact
# Result (2026-12-13, 14 iterations, 14 min on one core): iteration 11 (best selection score) on 50 held-out
# Swap Goal trials 0.585 (728f1700: 0.598). The same tier warm from cap1_662f8b4b.pt is contact_cap1_train.yaml (shipped 2026-12-13 as 7820f6bf).
base: contact_cap1_train.yaml  # this recipe, with the keys below changed
seed: 7
init_checkpoint: round3_728f1700.pt
init_checkpoint_hash: 728f1700
