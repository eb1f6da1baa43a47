"""The growing actin network (docs/model.md §7; docs/growth.md).

Modules: ``options`` (GrowthOptions, Stop, default_stop), ``result`` (the plain-data
GrowthResult), ``forward`` (GrowthModel), ``body``, ``newton``, ``continuation``, ``traction``,
``sensitivity``, ``material``, ``discretisation`` (the FE arrays and their cache), ``assembly``
(numpy forms), ``fe`` and ``mesh`` (NGSolve), ``factor``, ``profiles`` (tanh_profile,
growth_profile.csv), ``figures``, ``io``, ``vtk``. Nothing is imported here; only ``fe``,
``mesh`` and ``vtk`` import NGSolve, so a growth run whose discretisation is cached loads none.
"""
