"""armswing: optimal walking gaits of a planar biped with and without arm swing."""

from armswing.model import Biped, BipedParameters

__all__ = ["Biped", "BipedParameters"]
