words: 20
emk:
  spin:
    pyramid_levels: [.NAN]
covatures: "PDNKk"
