# Experiment: the shipped leg with a Huber imitation loss (dagger.loss huber-clip, huber_delta 0.1 = 5 % of full
# thrust): raw-output errors beyond 0.1 cost linearly, not squared. The infeasible-QP labels (0.8 % of the samples)
# carry 18 % of the student's squared error and the contact tier costs 13x the free-flight error: a few labels the
# student cannot fit pull on all of it. One leg from 57348104, seed 52:
#   learn-hil train learn_hil/policies/huber10_train.yaml --out /work/train_huber10
# Result (2026-12-14, thirteenth session; 21.5 min on one core next to another run): average.pt (iterations 7-13,
# hash aebde870). 50 held-out Swap Goal trials, sweep seeds 0-3: 0.897 / 0.887 / 0.900 / 0.902, mean 0.897
# (57348104: 0.905 / 0.922 / 0.890 / 0.943, mean 0.915); quad-quad 4.5-6.5 %, obstacle 7-10 % of the quads, the same
# kinds of failure as before. Not better: not shipped.
base: dropcol_train.yaml  # this recipe, with the keys below changed
seed: 52
init_checkpoint: dropcol_57348104.pt
init_checkpoint_hash: '57348104'
dagger:
  loss: huber-clip
  huber_delta: 0.1
