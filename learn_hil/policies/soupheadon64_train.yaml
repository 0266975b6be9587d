# The head-on leg (headon_train.yaml) from the soup 7e61454d (soup4_7e61454d.pt: the mean of the weights of
# 372de924 and its three head-on legs headonleg2, headon2 and headonwalls; Swap Goal far above each of them, the
# swap missions below), seed 64 (thirty-fifth session). Gave 21b4efa5 (20.6 min with --workers 1 beside the other
# leg and evaluations): bilateral_swap.yaml 0.000 (qq 1.000) in sim (10 trials), the bilateral-swap scenario 0.750 (seed 0): the
# leg does not give the soup the head-on skills back (default_eval.md, thirty-fifth session).
base: headon_train.yaml
seed: 64
init_checkpoint: soup4_7e61454d.pt
init_checkpoint_hash: 7e61454d
