"""The path-family ladder."""
