"""Two fingers around a polygon (thesis chapter 2).

Modules
-------
contact     nodes and rectangles of contact space
predicates  free directions, normal cones, ray casts
graph       the lazy augmented caging graph
grasp       target grasps: placement and squeeze
cage        caging sets around one grasp (lazy search)
placement   fingers anywhere in free space: one cast, then contact space
discs       disc fingers: a certified interval from two polygonal approximations
disc_trees  disc fingers from a cached per-(object, radius) state and its merge trees
extent      caging sets as intervals of s
fields      d on the whole contact space, vectorised
minima      local minima and immobilizing grasps
stretch     stretching cages: local maxima, the superlevel graph, its search
mergetree   all grasps in one pass (join tree with tunnel edges)
classify    minimum / saddle / maximum, feasibility
holes       both fingers inside a hole (Fig. 2.19a)
ring        one finger in a hole, the other outside: the rotation opening (Fig. 2.19b)
listing     whole-polygon listings
report      JSON-ready grasp and polygon descriptions
cli         the grasps2d / cage2d / demo subcommands
"""

from __future__ import annotations

from ..lazy import lazy_exports

# The public names load their modules on first use, so ``caging --help`` and the CLI's other
# subcommands do not pay for scipy and the merge tree.
_EXPORTS = {
    "CageResult": "cage",
    "cage2d": "cage",
    "ContactSpace": "contact",
    "critical_points": "listing",
    "immobilizing_grasps": "listing",
    "MergeTree": "mergetree",
    "build_merge_tree": "mergetree",
    "PlacementResult": "placement",
    "cage_placement": "placement",
    "cage2d_stretch": "stretch",
    "stretching_grasps": "stretch",
}

__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS, globals())
