# The carry chain (carrychain_train.yaml: the half chain's five legs with carry_dataset) with every later leg also
# starting its Adam optimiser from the state the leg before ended with (carry_optimizer), not afresh (twenty-fourth
# session):
#   OMP_NUM_THREADS=1 learn-hil train learn_hil/policies/carryopt_train.yaml --out /work/train_carryopt --workers 2
# Why: with the samples carried, every later leg still dipped in its first iterations (the quick evaluation of
# carrychain_train.yaml's legs 2-4 at their first iteration 0.73 / 0.58 / 0.71, at their last 0.90 / 0.92 / 0.94).
# Each leg restarts the learning rate at 1e-3, and a fresh Adam makes its first steps about the learning rate in
# every weight whatever the gradient; carried moments scale them by what the gradients have been.
# Result: stopped in leg 2 after 10 of its 14 iterations (twenty-fourth session), since the dip was the same. Leg 1
# rebuilt e361a66e bit for bit (22.5 min). Leg 2's iterations 0-9 against the carry chain's (same samples at
# iteration 0): the first-epoch loss at iterations 0-2 0.00420 / 0.00439 / 0.00429 against 0.00420 / 0.00436 /
# 0.00434, the quick evaluation's Swap Goal 0.69 / 0.81 / 0.77 / 0.85 / 0.73 / 0.81 / 0.83 / 0.77 / 0.81 /
# 0.83 (mean 0.79) against 0.73 / 0.88 / 0.75 / 0.81 / 0.79 / 0.83 / 0.88 / 0.85 / 0.79 / 0.77 (0.81). So carrying
# Adam's moments does not remove the dip (nor did a third of the learning rate, lowlr2_train.yaml). The chain was
# not finished; `--resume` into /work/train_carryopt would go on from leg 1's kept optimizer.pt.
chain:
  - halfleg1_train.yaml
  - halfleg2_train.yaml
  - halfleg3_train.yaml
  - halfleg4_train.yaml
  - epochs5_train.yaml
carry_dataset: true
carry_optimizer: true
