base: halfleg4_train.yaml  # this recipe, with the keys below changed
dagger:
  epochs: 6
