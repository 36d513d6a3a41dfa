"""Interior orientation and image refinement: the first steps of the chain.

``transform`` (the fiducial transforms fitted to measured marks), ``record`` (its
JSON record), ``refine`` (lens distortion, atmospheric refraction and earth
curvature), ``raw`` (the raw chain: marks -> interior -> refined image
coordinates, as orient and strip use it), ``synthetic`` (simulated scans)."""
