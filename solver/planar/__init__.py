"""Two fingers around a polygon (thesis chapter 2).

Modules
-------
contact     nodes and rectangles of contact space
predicates  free directions, normal cones, ray casts
graph       the lazy augmented caging graph
grasp       target grasps: placement and squeeze
cage        caging sets around one grasp (lazy search)
extent      caging sets as intervals of s
report      JSON-ready grasp and polygon descriptions
"""

from .cage import CageResult, cage2d
from .contact import ContactSpace

__all__ = ["CageResult", "ContactSpace", "cage2d"]
