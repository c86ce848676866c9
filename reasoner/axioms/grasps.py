"""Which robot grasp (the 6-type taxonomy of SPEC §1) a planned grasp uses.

The rule, in order:
1. the object's entry in ``GRASP_TABLE`` (by shape: handles take a power small-diameter grasp,
   big containers a power large-diameter one, round things a power spherical one, flat things a
   precision large-diameter one);
2. otherwise, an object the plan uses as a tool (an action's first argument) gets a power
   small-diameter grasp (``Grasp_PoS(LeftHand, Knife)`` in the thesis), any other object a
   precision small-diameter grasp (``Grasp_PrS(RightHand, Tofu)``).
"""
from __future__ import annotations

from ..observations import RobotGrasp

__all__ = ["GRASP_TABLE", "grasp_for"]

_HANDLES = ("knife", "cleaver", "spatula", "spoon", "fork", "whisk", "tongs", "brush", "spreader",
            "peeler", "saw", "hammer", "screwdriver", "ladle", "chopsticks")
_LARGE = ("bowl", "pot", "pan", "pitcher", "bucket", "blender", "jar", "bottle", "cup", "mug", "box")
_ROUND = ("apple", "ball", "lemon", "tomato", "onion", "egg", "orange", "potato", "pepper")
_FLAT = ("plate", "board", "plank", "tray", "lid", "bread")

GRASP_TABLE: dict[str, RobotGrasp] = {
    **{o: RobotGrasp.POWER_SMALL for o in _HANDLES},
    **{o: RobotGrasp.POWER_LARGE for o in _LARGE},
    **{o: RobotGrasp.POWER_SPHERICAL for o in _ROUND},
    **{o: RobotGrasp.PRECISION_LARGE for o in _FLAT},
}


def grasp_for(obj: str, used_as_tool: bool) -> RobotGrasp:
    """The grasp type for picking up ``obj`` (see the module's rule)."""
    key = obj.lower()
    if key in GRASP_TABLE:
        return GRASP_TABLE[key]
    return RobotGrasp.POWER_SMALL if used_as_tool else RobotGrasp.PRECISION_SMALL
