# Experiment: a fourth leg of the from-scratch mirrored chain, from its soft-fallback third leg (f39b431f), with the
# soft fallback again and a new seed:
#   learn-hil train learn_hil/policies/scratchsoftleg4_train.yaml --out /work/train_scratchsoftleg4
base: scratchsoftleg3_train.yaml  # this recipe, with the keys below changed
seed: 55
init_checkpoint: scratchsoftleg3_f39b431f.pt
init_checkpoint_hash: f39b431f
