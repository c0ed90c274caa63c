"""The built-in scene kinds' plug-ins: riser, vertical_pipe, pipe, box, and wedge (what riser and pipe share).

Each module subclasses :class:`foamcouple.scene_kinds.SceneKind` and registers its kind there; ``foamcouple``'s
``__init__`` imports every module of this package. Adding a scene kind = one module here (a ``SceneKind`` and
``register``), one ``data/cases/<name>.toml`` and, for an OpenFOAM case, its templates.
"""
