"""The ``caging`` command line, above the library it drives.

Layers (``tests/test_layering.py`` checks them): :mod:`solver` is pure computation and
imports nothing of ours; :mod:`schemas` holds the API models and imports neither the solver
nor the service; :mod:`service` uses both; this package sits on top and may use all three.

Modules
-------
main      the dispatcher (``caging = caging_cli.main:main``) and option parsers every family shares
planar    ``caging cage2d``, ``grasps2d``, ``demo``
fingers   ``caging cage2d --at`` / ``--radius`` (fingers anywhere, disc fingers)
spatial   ``caging cage3d``, ``grasps3d``
robust3   ``caging robust3``
serve     ``caging serve``, ``caging hash-key``

Moved here from ``solver.cli``, ``solver.planar.cli``, ``solver.planar.cli_fingers``,
``solver.spatial.cli``, ``solver.robust3.cli`` and ``service.cli``. The old modules are gone
rather than kept as forwarding shims: a shim in ``solver`` would have to import this package,
and with it the service, which is exactly the dependency the move removes. The console
script, every subcommand and every flag are unchanged; ``python -m solver.cli`` becomes
``python -m caging_cli``.
"""

from .main import main

__all__ = ["main"]
