"""The application (docs/model.md §10): the command line, the commands' stages and files, the
whole pipeline, many sites, the figures, the report, the ParaView files and the background
drawing worker. It calls the physics of ``endoforce.forces``, ``shapes``, ``actin``,
``inverse`` and the study runner of ``endoforce.study``; nothing but the console entry point
(``endoforce.entry``) imports it (tests/test_layers.py).
"""
