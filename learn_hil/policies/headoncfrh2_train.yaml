# headoncfrh_train.yaml once more, seed 1062, from its average c9d4d8b6 (thirty-fifth session). Gave 0d795a2a: the
# bilateral-swap scenario 0.517 / 0.550 (seeds 0 / 1), from 0.775 / 0.658: a second leg of the same recipe
# undoes the first one's gain (default_eval.md, thirty-fifth session).
base: headoncfrh_train.yaml
seed: 1062
init_checkpoint: headoncfrh_c9d4d8b6.pt
init_checkpoint_hash: c9d4d8b6
