# A soup (learn_hil/train/soup.py, thirty-fifth session): the shipped leg 372de924 (headon_train.yaml, from 4e53e8a3)
# and its three head-on legs, each from its average, averaged weight by weight:
#   OMP_NUM_THREADS=1 learn-hil train learn_hil/policies/soup4_train.yaml --out DIR --workers 2 --no-eval
# The mean of 372de924 and the three legs' averages as the thirty-fourth session trained them is 7e61454d
# (soup4_7e61454d.pt): Swap Goal 0.967 over sweep seeds 0-15, 0.005 below the SBC, but the swap missions far
# below 372de924 (default_eval.md, thirty-fifth session). Not shipped. Rebuilt from this recipe with --workers 1
# (52.3 min beside evaluations): 372de924, b527d25e, d381bbca, ab7d6b21 and the soup 7e61454d, bit for bit.
soup:
  - headon_train.yaml
  - {recipe: headonleg2_train.yaml, from: 1}
  - {recipe: headon2_train.yaml, from: 1}
  - {recipe: headonwalls_train.yaml, from: 1}
