"""eqbench from Python: the true eye, the equalizers, dataset folders, the harness's objective of
a window, and a Gymnasium-style environment over a dataset's windows (docs/python.md).

The C++ work happens in eqbench._core (the code the harness runs, bit for bit); waveforms are
numpy arrays, read in place when they are contiguous float32 and returned without copies.
"""

from eqbench._core import (
    MIN_RAW_AREA_MV_PS,
    Dataset,
    EyeResult,
    LatentModel,
    Objective,
    equalize,
    eye,
    generate,
    improvement_percent,
    param_names,
    window_features,
)
from eqbench.env import Box, EqualizerEnv

__all__ = [
    "MIN_RAW_AREA_MV_PS",
    "Box",
    "Dataset",
    "EqualizerEnv",
    "EyeResult",
    "LatentModel",
    "Objective",
    "equalize",
    "eye",
    "generate",
    "improvement_percent",
    "param_names",
    "window_features",
]
