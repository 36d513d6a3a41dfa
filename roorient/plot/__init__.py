"""Pictures: what a picture shows (``data``, numpy only) and how it is drawn (``draw``,
matplotlib, imported lazily)."""
