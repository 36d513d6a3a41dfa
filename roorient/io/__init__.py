"""Reading files: the one table reader and the file kinds it reads, and strip manifests.

    table.py        the reader's interface: groups of rows and their rules (re-exports
                    the parts below)
      source.py     opening a source, decoding its lines (BOM, UTF-16, NUL, limits)
      header.py     column specs (Column, Kind), preamble metadata, the header
      fields.py     cells and rows: delimiter, quotes, blank rows, numbers, group rules
      seen.py       the model ids met so far (SeenIds)
    kinds.py        the file kinds as data: PARALLAX, LAYOUT, IMAGE_PAIR
    parallax.py     read_models: parallax files, one ParsedModel per model
      careful.py    ParsedModel and the row-by-row path
      fast.py       the chunked path of big strip files (read_blocks)
      clean_chunk.py  one clean chunk parsed with numpy into a ParsedBlock
      blocks.py     ParsedBlock, CHUNK_END
    images.py       read_image_pair: image coordinates of a stereo pair
    marks.py        read_marks, read_photos: the photos of a long-form file (PhotoRows)
    observations.py read_observations: the long form photo, point, x, y[, sigma], its
                    metadata and its pairs (ObservationFile, Observations)
    ground.py       read_control, read_model_points: object-space points
    layout.py       read_layout: planned points for ``roorient design FILE``
    manifest.py     strip manifests (YAML)
"""
