"""A stereo pair from image coordinates: relative orientation and its record.

``iterate`` (eq. (1) iterated, the robust iteration, ``orient_pair`` for every
criterion), ``rays`` (intersection, the checked input), ``coplanarity`` and
``collinearity`` (the other two criteria), ``precision`` (sigma X, Y, Z of the
model points), ``degenerate`` (the geometry in words), ``ransac`` (the robust
start), ``sanity`` (plausibility of the focal length), ``result`` (the frozen
result and its record)."""
