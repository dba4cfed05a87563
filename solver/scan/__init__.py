"""From a scan to an outline (thesis section 2.10): point clouds and meshes to simple polygons.

Modules
-------
clouds   read point clouds: PLY, XYZ/CSV text, NumPy ``.npy``, inline arrays
plane    project points onto a plane: a given normal, the best-fitting plane, a stable pose
outline  concave hull and simplification with a reported Hausdorff bound eps;
         mesh cross-sections and silhouettes
"""
