"""Pure numpy/scipy kinematics: knows nothing of CAD, meshes or TOML."""
from .body import BodyMotion, PointMotion
from .cardan import CardanMotion, CardanPair
from .fourbar import Classification, Event, FourBar, FourBarMotion

__all__ = ["BodyMotion", "PointMotion", "CardanPair", "CardanMotion", "FourBar", "FourBarMotion",
           "Classification", "Event"]
