# The from-scratch chain in one command: the mirrored scratch hour and two mirrored legs of the shipped recipe, each
# leg warm-started from the previous leg's average (learn_hil/train/chain.py):
#   learn-hil train learn_hil/policies/scratchchain_train.yaml --out /work/train_scratchchain
# Each leg's recipe, with its results, is in its own file; a leg that rebuilds the committed warm start of the next
# one bit for bit is reported as such (56689625 -> 1d734f6b -> eaba7638 on this 2-core machine, 63 min with
# --workers 2).
chain:
  - scratchmirror_train.yaml
  - scratchmirrorleg2_train.yaml
  - scratchmirrorleg3_train.yaml
