"""The optimisation pipeline of the paper's Fig. 2: s-d range sweep, GrammarWriter, phenotype parser,
sequential / parallel / hybrid approaches, and a CMA-ES baseline.

The package is callable: `equigait.optimise(horse, out=...)` is `equigait.optimise.library.optimise`
(a module named like the public function would otherwise hide it once the package is imported).
"""

from __future__ import annotations

import sys
import types
from typing import Any


class _CallablePackage(types.ModuleType):
    def __call__(self, *args: Any, **kwargs: Any) -> Any:
        from equigait.optimise.library import optimise

        return optimise(*args, **kwargs)


sys.modules[__name__].__class__ = _CallablePackage
