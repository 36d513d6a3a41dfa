# A strip manifest for `roorient adjust samples/strip-manifest.yaml`.
# Files are relative to this manifest's folder.  Precedence for base and
# height: --base/--height > an entry's value > defaults > the file's own.
strip: sample strip (five models of strip.csv, then two single-model files)
defaults:
  base: 88.0            # mm at model scale
models:
  - file: strip.csv      # all five models of the file (their base column is overridden)
  - file: model20.csv
    base: 90.0
  - file: gruber6.csv
    model: G6            # a file of one model: the model gets this name
    base: 90.0
    height: 152.0
