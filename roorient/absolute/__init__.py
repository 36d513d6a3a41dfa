"""Absolute orientation: the 7-parameter similarity from model to object space.

``similarity`` (the fit), ``precision`` (the object-space std of the model's
points), ``result`` (the frozen result and its record)."""
