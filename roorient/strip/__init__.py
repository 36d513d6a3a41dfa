"""Strips of models joined by successive model connection.

``orient`` (the strip's pairs oriented and chained), ``chain`` (scale transfer and
projection centres), ``propagate`` (the precision carried along the strip),
``result`` (the record), ``simulate`` (synthetic strips)."""
