seed: 303
codebook:
  words: 200
  max_frames: 0
spin:
  radius: 0.04
  normals: {half_window: 3, method: depth}
emk:
  spin:
    strongest_per_word: false
    pyramid_levels: [1, 2]
covariance:
  features: "PDNKk"
