"""equigait: physics-based horses of any age, walked by spring-damper muscles, gaits evolved with GE.

    import equigait as eg
    horse = eg.Horse(age_days=365)
    metrics = horse.simulate(cycles=10)
    run = eg.optimise(horse, approach="sequential", out="runs/y")
    eg.ge                      # Grammatical Evolution on any problem

The names are loaded on first use, so `import equigait` stays cheap (no numpy, no MuJoCo).
"""

from __future__ import annotations

import importlib
from typing import Any

__version__ = "0.1.0"

_LAZY = {"Horse": "equigait.api", "Run": "equigait.api"}
# `optimise` is the package equigait.optimise, which is callable: eg.optimise(horse, out=...)
_SUBMODULES = ("ge", "optimise", "anatomy", "gait", "physics", "fitness", "io", "jobs", "errors")
__all__ = ["Horse", "Run", "__version__", "ge", "optimise"]


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    if name in _SUBMODULES:
        return importlib.import_module(f"equigait.{name}")
    raise AttributeError(f"module 'equigait' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted({*globals(), *_LAZY, *_SUBMODULES})
