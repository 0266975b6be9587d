# headoncfnm_train.yaml (no mirror) with the expert's right-hand deadlock rule on (thirty-fifth session): a blocked
# drone's desired acceleration gets a bias to its right (control/deadlock.py), the same rule for every drone, so the
# labels of head-on meetings carry one convention (both turn right) instead of whichever way noise tips the QP.
# Gave c9d4d8b6 (headoncfrh_c9d4d8b6.pt; 15.2 min beside evaluations: the rule is numpy in the rollouts): the
# bilateral-swap scenario 0.775 / 0.658 / 0.792 (seeds 0-2, 0.742 over 90 trials), but Swap Goal 0.893 on sweep
# seeds 0-5, lower than headoncfnm's c9dc3f5c on all six (-0.020): the bias changes the paper design's labels too
# (default_eval.md, thirty-fifth session).
base: headoncfnm_train.yaml
expert:
  deadlock_resolution: true
