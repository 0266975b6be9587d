# Experiment: a fifth leg of the from-scratch mirrored chain, from its fourth leg (064b13d5, the shipped default.pt),
# with the soft fallback again and a new seed:
#   learn-hil train learn_hil/policies/scratchsoftleg5_train.yaml --out /work/train_scratchsoftleg5
# Result (2026-12-20, sixteenth session; 94 min on one core beside evaluations and a CI run, on the slow machine):
# average.pt (iterations 7-13, hash 80809408, kept as scratchsoftleg5_80809408.pt). 50 held-out Swap Goal trials,
# sweep seeds 0-7: 0.922 / 0.902 / 0.935 / 0.965 / 0.973 / 0.938 / 0.927 / 0.917, mean 0.935 (064b13d5, the shipped
# leg before it: 0.919, paired +0.016, standard error 0.008, higher on 6 seeds; 57348104: 0.915; the SBC 0.977, so
# 0.042 from it: inside issue 8's 0.05). Straight Line sweep seed 0: 1.000 / 1.000. Hover (hover.yaml, seeds 0 / 1):
# 0.015 / 0.015 m. Gap test (20 trials per gap): 1.00 at every gap, 0.6 to 0.2 m. Unused sweep seeds 8 / 9: 0.932 /
# 0.940 (the SBC on seed 8: 0.980). The candidate to ship next: not yet flown on the rest of seeds 8-15, the comm
# sweep, Straight Line seed 1 or the bilateral swap.
base: default_train.yaml  # this recipe, with the keys below changed
seed: 56
init_checkpoint: default.pt
init_checkpoint_hash: 064b13d5
