"""Orientation from image coordinates: relative orientation of a pair (iterating eq. (1),
with an independent coplanarity solution) and its record."""
