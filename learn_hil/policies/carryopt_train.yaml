# The carry chain (carrychain_train.yaml: the half chain's five legs with carry_dataset) with every later leg also
# starting its Adam optimiser from the state the leg before ended with (carry_optimizer), not afresh (twenty-fourth
# session):
#   OMP_NUM_THREADS=1 learn-hil train learn_hil/policies/carryopt_train.yaml --out /work/train_carryopt --workers 2
# Why: with the samples carried, every later leg still dipped in its first iterations (the quick evaluation of
# carrychain_train.yaml's legs 2-4 at their first iteration 0.73 / 0.58 / 0.71, at their last 0.90 / 0.92 / 0.94).
# Each leg restarts the learning rate at 1e-3, and a fresh Adam makes its first steps about the learning rate in
# every weight whatever the gradient; carried moments scale them by what the gradients have been.
chain:
  - halfleg1_train.yaml
  - halfleg2_train.yaml
  - halfleg3_train.yaml
  - halfleg4_train.yaml
  - epochs5_train.yaml
carry_dataset: true
carry_optimizer: true
