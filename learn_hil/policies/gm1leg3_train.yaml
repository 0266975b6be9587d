# The recipe of c25874de (gm1leg3_c25874de.pt; named default_train.yaml while it was the shipped default,
# 2026-12-13): the third leg of the faster-and-wider expert, the chain contact_cap1_train.yaml (7820f6bf) ->
# gm1_train.yaml (gm1_13023d03.pt) -> gm1leg2_train.yaml (gm1leg2_4a416b28.pt) -> this file (see default_eval.md):
#   learn-hil train learn_hil/policies/gm1leg3_train.yaml --out /work/train_gm1leg3s15
# The 8ecaca8f recipe (clip10_train.yaml) with a training expert of class-K gain 1.0 (reference 0.2) that keeps
# 8 cm from obstacle surfaces (reference 5 cm, 4 mm more than the collision radius); the expert alone flies
# Swap Goal 0.994 (20 trials; the reference-gain ToF-view expert 0.969, incomplete 0.20). The weights of
# iterations 7-13 are averaged (dagger.average_from) into average.pt -> c25874de. 14 iterations, 22 min on one
# core (two runs sharing the 2 cores). The same leg with seed 16 (gm1leg3s16_train.yaml): Swap Goal 0.812.
base: gm1_train.yaml  # this recipe, with the keys below changed
seed: 15
init_checkpoint: gm1leg2_4a416b28.pt
init_checkpoint_hash: 4a416b28
