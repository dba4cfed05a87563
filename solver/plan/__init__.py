"""Grasp plans: what a robot can act on (thesis sections 2.9 and 2.10).

Modules
-------
band     the proven uncertainty band of the containment model (grow / erode by eps)
capture  capture regions of a caging set, as polygons, and their sampling check
ranking  grasps ranked by robustness, each with its regions and opening window
cli      the ``caging plan`` subcommand
"""
