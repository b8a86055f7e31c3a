"""Wind fields. Each has ``velocity(t, position)``, ``velocity_rate(t, position)`` and
``angular_velocity(t, position)`` (half the curl), for a point (3,) or many (N, 3)."""
from ._core.wind import Constant, WindField

__all__ = ["WindField", "Constant"]
