"""The roorient command line: click + rich, thin.  One module per command."""
