"""Two fingers around a polygon (thesis chapter 2).

Modules
-------
contact     nodes and rectangles of contact space
predicates  free directions, normal cones, ray casts
graph       the lazy augmented caging graph
grasp       target grasps: placement and squeeze
cage        caging sets around one grasp (lazy search)
placement   fingers anywhere in free space: one cast, then contact space
extent      caging sets as intervals of s
fields      d on the whole contact space, vectorised
minima      local minima and immobilizing grasps
mergetree   all grasps in one pass (join tree with tunnel edges)
classify    minimum / saddle / maximum, feasibility
listing     whole-polygon listings
report      JSON-ready grasp and polygon descriptions
cli         the grasps2d / cage2d / demo subcommands
"""

from .cage import CageResult, cage2d
from .contact import ContactSpace
from .listing import critical_points, immobilizing_grasps
from .mergetree import MergeTree, build_merge_tree
from .placement import PlacementResult, cage_placement

__all__ = [
    "CageResult",
    "ContactSpace",
    "MergeTree",
    "PlacementResult",
    "build_merge_tree",
    "cage2d",
    "cage_placement",
    "critical_points",
    "immobilizing_grasps",
]
