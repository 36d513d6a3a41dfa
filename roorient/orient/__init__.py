"""Orientation from image coordinates: relative orientation of a pair and its record.

``relative`` (eq. (1) iterated, the robust iteration, ``orient_pair`` for every
criterion), ``rays`` (intersection, the checked input), ``coplanarity`` and
``collinearity`` (the other two criteria), ``precision`` (sigma X, Y, Z of the
model points), ``degenerate`` (the geometry in words), ``ransac`` (the robust
start), ``result`` (the frozen result and its record)."""
