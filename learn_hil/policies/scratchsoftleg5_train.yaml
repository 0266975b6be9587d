# Experiment: a fifth leg of the from-scratch mirrored chain, from its fourth leg (064b13d5, the shipped default.pt), with the soft fallback
# again and a new seed:
#   learn-hil train learn_hil/policies/scratchsoftleg5_train.yaml --out /work/train_scratchsoftleg5
# Result: pending (2026-12-20, sixteenth session).
base: default_train.yaml  # this recipe, with the keys below changed
seed: 56
init_checkpoint: default.pt
init_checkpoint_hash: 064b13d5
