"""Membranes of any depth (docs/model.md §12): the meridian r(s), z(s), psi(s) of an axisymmetric
membrane parametrised by arc length from the pole, valid where the profile folds back (necks,
tubes), and everything computed on it.

- :mod:`~endoforce.forces.meridian.geometry`: the :class:`Meridian` and its curvatures.
- :mod:`~endoforce.forces.meridian.ingest`: traced halves by arc length -> the mean meridian.
- :mod:`~endoforce.forces.meridian.mechanics`: shape-equation forces, tension, the axial stress
  resultant.
- :mod:`~endoforce.shapes.forward`: the forward shape solver (force -> shape).
"""

from endoforce.forces.meridian.geometry import Meridian

__all__ = ["Meridian"]
