"""Incipient motion of ellipsoidal sediment particles: analytic statics and an implicit 2-D DEM.

A reproduction of "Incipient motion for non-cohesive sediment ellipsoidal particles by the
discrete element method (DEM)"; see the book for the derivation next to the code.
"""

from .parameters import PRESETS, Parameters
from .pocket import MODES, pocket, rest_pose
from .reference_curves import reference_band, reference_curves
from .threshold import panel_curves, threshold

__version__ = "0.1.0"

__all__ = ["Parameters", "PRESETS", "MODES", "pocket", "rest_pose", "panel_curves", "threshold",
           "reference_curves", "reference_band", "__version__"]
