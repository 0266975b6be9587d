# The from-scratch chain of the previous default 80809408 (scratchchain_80809408.pt) in one command: the mirrored
# scratch hour, a mirrored leg of the recipe of the default before 064b13d5 (dropcol_train.yaml), the same leg with the expert's soft fallback, and two
# more such legs (scratchsoftleg4_train.yaml, default_train.yaml), each leg warm-started from the previous leg's
# average (learn_hil/train/chain.py):
#   learn-hil train learn_hil/policies/scratchchain_train.yaml --out /work/train_scratchchain
# Each leg's recipe, with its results, is in its own file; a leg that rebuilds the committed warm start of the next
# one bit for bit is reported as such (56689625 -> 1d734f6b -> f39b431f -> 064b13d5 -> 80809408).
# Time (thirteenth session's 2-core machine, --workers 2): 25.8 + 18.4 min for the first two legs measured; the third
# (19.1 min without the soft fallback, which costs about 10 % more rollout time) and the fourth and fifth about 21 min
# each: about 65 min to f39b431f, about 107 min to 80809408.
# With the current code (the SBC QP in C, the fit on two threads: 1.57x on the shipped leg's first two iterations)
# about 70 min there (estimated), about 2.6 h on the nineteenth session's machine (27.9 min for the last leg).
# Result: on Swap Goal sweep seeds 0-7 (50 trials each) f39b431f flies 0.911, 064b13d5 0.919, 80809408 0.935 (0.926 on
# the unused seeds 8-15; the SBC 0.977 / 0.966). Its third leg was scratchmirrorleg3_train.yaml (eaba7638, 0.900 on
# the same seeds) until the fifteenth session; it ended with the fourth leg 064b13d5 in the sixteenth session.
chain:
  - scratchmirror_train.yaml
  - scratchmirrorleg2_train.yaml
  - scratchsoftleg3_train.yaml
  - scratchsoftleg4_train.yaml
  - default_train.yaml
