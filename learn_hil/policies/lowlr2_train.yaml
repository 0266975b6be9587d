# Experiment: leg 2 of the half chain (halfleg2_train.yaml) starting at a third of its learning rate, 3e-4 instead of
# 1e-3 (still ending at 1e-4), from the half chain's leg 1 (halfleg1_e361a66e.pt, what halfleg1_train.yaml rebuilds
# bit for bit), twenty-second session:
#   OMP_NUM_THREADS=1 learn-hil train learn_hil/policies/lowlr2_train.yaml --out /work/train_lowlr2 --workers 2
# Why: every warm-started leg of every chain dips in its first iterations. One fit of the half chain's leg 3 at 1e-3
# flew 0.52 in the quick evaluation (48 Swap Goal trials), at 3e-4 0.75, at 1e-4 0.77 (same samples), and the next
# iteration's on-policy loss was 0.0032 / 0.0015 / 0.0013.
# Result (12.7 min, a short test run beside it): average 60c0641f. Quick evaluation over the 14 iterations: 0.88 /
# 0.65 / 0.63 / 0.56 / 0.67 / 0.71 / 0.79 / 0.81 / 0.83 / 0.75 / 0.81 / 0.75 / 0.67 / 0.69, the average 0.83;
# halfleg2 from the same start (e4768442): 0.71 / 0.52 / 0.69 / 0.52 / 0.62 / 0.81 / 0.83 / 0.88 / 0.79 / 0.79 / 0.90
# / 0.88 / 0.85 / 0.83, the average 0.88. The dip came an iteration later and stayed, and the leg ended lower, so the
# chain of such legs was stopped after it. What removes most of the dip is the samples of the legs before
# (carrychain_train.yaml).
base: halfleg2_train.yaml  # this recipe, with the keys below changed
init_checkpoint: halfleg1_e361a66e.pt
init_checkpoint_hash: e361a66e
dagger:
  lr: 0.0003
