"""Robust three-finger caging of convex polygons (thesis chapter 4).

Three point fingers with hand shape ``sigma = (sigma1, sigma2, sigma3)``
(``sigma1 = |f2 - f3|``, ``sigma2 = |f3 - f1|``, ``sigma3 = |f1 - f2|``,
fingers numbered counter-clockwise) around a convex polygon. Free space
outside the polygon is cut by the bounding lines (exterior-angle bisectors)
into regions; a triad is one region per finger. The modules:

``geometry``     bounding lines, regions and their half-planes
``triads``       triads, transitions, unions and pruning
``hand``         hand-shape validity, the hand triangle, its angles
``arcs``         intersections of circular arcs (the closed-form tests' kernel)
``escape``       the single-transition escape test (Section 4.5.2)
``feasibility``  the feasibility test (Section 4.5.1)
``union``        a union of triads; classification of many shapes at once
``query``        one shape against a union, with what decided it
``shape_space``  the caging region H on a grid, its surface and inscribed ball
``placement``    the physical placement regions of each finger
``search``       pruning, ranking single triads, greedy unions
``api``          JSON in, JSON out (the service job kind ``robust3``)
``cli``          ``caging robust3``
"""
