# Leg 4 of carrytail_train.yaml: halfleg4_train.yaml with 2 fitting epochs instead of 5 (twenty-third session).
base: halfleg4_train.yaml  # this recipe, with the keys below changed
dagger:
  epochs: 2
