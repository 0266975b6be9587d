# Experiment: the shipped leg with a Huber imitation loss (dagger.loss huber-clip, huber_delta 0.1 = 5 % of full
# thrust): raw-output errors beyond 0.1 cost linearly, not squared. The infeasible-QP labels (0.8 % of the samples)
# carry 18 % of the student's squared error and the contact tier costs 13x the free-flight error: a few labels the
# student cannot fit pull on all of it. One leg from 57348104, seed 52:
#   learn-hil train learn_hil/policies/huber10_train.yaml --out /work/train_huber10
base: default_train.yaml  # this recipe, with the keys below changed
seed: 52
init_checkpoint: default.pt
init_checkpoint_hash: '57348104'
dagger:
  loss: huber-clip
  huber_delta: 0.1
