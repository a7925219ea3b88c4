"""Derivatives, builds, the KKT solver."""
