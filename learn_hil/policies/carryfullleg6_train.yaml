# The recipe of carryfullleg6_4e53e8a3.pt (hash 4e53e8a3), the default shipped from 2026-12-21 (twenty-eighth
# session): one more leg of the chains' last recipe (default_train.yaml, seed 57) from the carry chain's aab2d91e
# (carryfull_aab2d91e.pt, carryfull_train.yaml: 66.4 min from nothing), with a fresh DAgger dataset (no samples
# carried):
#   OMP_NUM_THREADS=1 learn-hil train learn_hil/policies/carryfullleg6_train.yaml --out /work/train_carryfullleg6 --workers 2
# Why: every leg trained with carried samples measured loses narrow gaps in some draw (aab2d91e: 0.2 m 9 of 20),
# every uncarried leg 3-5 of the from-scratch chain passes them all (f39b431f, 064b13d5, 80809408). Does one leg
# without the carried samples bring the gaps back and keep aab2d91e's Swap Goal?
base: default_train.yaml  # this recipe, with the keys below changed
seed: 57
init_checkpoint: carryfull_aab2d91e.pt
init_checkpoint_hash: aab2d91e
# Result (--workers 2 --no-eval; 25.3 min beside evaluations, about 13 expected alone): average.pt (iterations 7-13,
# hash 4e53e8a3) -> default.pt until 2026-12-25 (now carryfullleg6_4e53e8a3.pt). The gap test: 1.00 at every gap, 0.6-0.2 m. Swap Goal, 50 trials per sweep seed:
# seeds 0-7 0.927 / 0.948 / 0.917 / 0.970 / 0.968 / 0.948 / 0.912 / 0.910 (0.938), seeds 8-15 0.955 / 0.948 / 0.983 /
# 0.955 / 0.955 / 0.950 / 0.940 / 0.948 (0.954); over the 16 0.946: +0.013 against aab2d91e (paired, standard error
# 0.005), +0.016 against 80809408 (standard error 0.006), 0.026 below the SBC (standard error 0.007). Straight Line
# seeds 0 and 1: 1.000 / 1.000 each; hover 0.014 / 0.013 m; the comm sweep 1.000 / 1.000 at 50-5 Hz; the bilateral
# swap in sim 0.017 (default_eval.md).
# Drawn again on another machine (twenty-ninth session, an AVX2 AMD EPYC; 19.2 min alone, --workers 2 --no-eval):
# average 82d33a46, not 4e53e8a3 (the recipe is not bit for bit across machines). Swap Goal over sweep seeds 0-15
# 0.936 (-0.010 against 4e53e8a3, standard error 0.005; 0.035 below the SBC); the gap test 20 of 20 at every gap.
# Drawn by the current code (thirty-first session, the same AVX2 machine; 11.2 min alone, --workers 2 --no-eval):
# average 8a662114 (carryfullleg6_8a662114.pt), and a second run gave 8a662114 again, the same hash at every
# iteration. Swap Goal over sweep seeds 0-15 0.937 (-0.009 against 4e53e8a3, standard error 0.004), held-out seeds
# 16-31 0.929 (-0.012, standard error 0.003; 0.040 below the SBC); the gap test 20 of 20 at every gap; Straight Line
# seeds 0 / 1 0.998 / 1.000; hover 0.024 / 0.024 m. Not shipped: behind 4e53e8a3 on every table (default_eval.md).
