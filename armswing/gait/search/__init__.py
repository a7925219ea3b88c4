"""The multi-start search."""
