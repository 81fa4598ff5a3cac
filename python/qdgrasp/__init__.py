"""qdgrasp from Python: hands, objects, priors and physics evaluation of 6-DoF grasps, with numpy
arrays in and out (the C++ library behind it: docs/library.md; the module: docs/python.md).

    import qdgrasp, numpy as np
    hand = qdgrasp.load_hand("builtin:parallel")
    mug = qdgrasp.load_object("builtin:mug")
    ev = qdgrasp.Evaluator(hand, mug)
    out = ev.evaluate_genomes("contact_me_scs", np.random.uniform(-1, 1, (100, 7)), threads=2)
    out["success"], out["fitness"], out["poses"]          # (100,), (100,), (100, 7)

Errors raise ValueError (bad input: the message names the file, the field and the value) or
RuntimeError; evaluation releases the GIL, so Python threads evaluate in parallel.
"""
from ._qdgrasp import (  # noqa: F401
    Evaluator,
    Hand,
    Object,
    STATUS_NAMES,
    __version__,
    load_hand,
    load_object,
    map_genomes,
    methods,
)
