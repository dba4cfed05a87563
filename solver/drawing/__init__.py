"""Drawings of answers, made with numpy alone (no matplotlib at run time).

One module per picture:

* :mod:`.plane2d` — the polygon with the start placement, the immobilizing
  grasp, the punctures and the escape point (SVG).
* :mod:`.contact2d` — contact space, the torus ``(s1, s2)`` of the thesis's
  Figs. 2.10 and 2.17: contours of ``d``, caging sets shaded by level, the
  closed list by role, tunnel edges, grasp and punctures (SVG).
* :mod:`.stretch2d` — a stretching answer: the polygon with the grasp, the
  punctures and the boundary stretches each finger may occupy (SVG).
* :mod:`.mesh3d` — a mesh with both fingers, grasp, punctures and escape
  point, as binary glTF (trimesh) and as an SVG projection.
* :mod:`.robust3` — three fingers: the polygon with its bounding lines,
  regions and the placement regions of the most robust shape, and slices of
  the shape-space caging region ``H`` (SVG).

Every function takes the solver's result dict (the API's result shape) and
returns a document (``str`` for SVG, ``bytes`` for glTF).
"""
