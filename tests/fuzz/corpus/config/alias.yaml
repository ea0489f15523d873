laser: &x
  lambda: 0.5
fusion: *x
