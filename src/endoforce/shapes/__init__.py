"""The forward problem (docs/model.md §12.2-§12.4, §12.8): the membrane's shape under a given
actin force. ``forward`` (the shape equations as a boundary-value problem, solved by scipy's
``solve_bvp``), ``loads`` (the actin force's profile; the coat is :mod:`endoforce.forces.coat`'s)
and ``continuation`` (force-depth curves through the force peak). Pure: no files.
"""
