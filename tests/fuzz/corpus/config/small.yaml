laser:
  lambda: 0.5
  layers: [0, 1]
fusion: {min_alpha: 0.1}
temporal:
  stereo_independence: 0.3
