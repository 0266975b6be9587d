# headoncf_train.yaml without the left-right mirror of the fitting samples (thirty-fifth session): in head-on traffic
# a drone's scene is nearly its own mirror image, so the mirror gives nearly the same observation the expert's
# swerve and the opposite swerve as labels, and the student learns their mean: straight on. Gave c9dc3f5c (7.3 min,
# --workers 2): the bilateral-swap scenario 0.633 / 0.667 / 0.633 (seeds 0-2; with the mirror 0.572 over the same
# 90 trials), Swap Goal 0.922 over sweep seeds 0-15 (-0.002 against its warm start cf037299, standard error 0.008;
# 0.049 below the SBC; seed 0 0.900) (default_eval.md, thirty-fifth session).
base: headoncf_train.yaml
dagger:
  mirror: false
