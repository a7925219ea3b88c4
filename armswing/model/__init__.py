"""The biped model: parameters, kinematics, dynamics, impact, inverse geometry."""

from armswing.model.biped import Biped
from armswing.model.parameters import BipedParameters, Foot, Link

__all__ = ["Biped", "BipedParameters", "Foot", "Link"]
