"""Phenotypes a user wrote by hand, played on a run's horse (`equigait play`)."""

from __future__ import annotations

import numpy as np

from equigait.anatomy.names import gait_channels
from equigait.errors import InputError
from equigait.gait import Gait
from equigait.optimise.evaluate import Candidate
from equigait.optimise.phenotype import check_gait, check_sd, gait_of, parse_phenotype, sd_of
from equigait.optimise.rundir import RunDir
from equigait.optimise.space import gait_space, sd_space


def load_phenotype(run: RunDir, base_gait: Gait, text: str, *, source: str) -> Candidate:
    """A phenotype checked against the bounds of the run's first grammars (gait around the base
    gait, s-d around the sweep's values); parts it leaves out come from the run's best result, or
    from the base gait and the sweep when the run has not finished."""
    sw = run.sweep()
    if sw is None:
        raise InputError("the run has no s-d sweep yet: run `equigait optimise` first", source=str(run.root))
    ph = parse_phenotype(text, source=source)
    gait, k, b = base_gait, np.array(sw.k), np.array(sw.b)
    best = run.file("best_phenotype.txt")
    if best.exists():
        bp = parse_phenotype(best.read_text(encoding="utf-8"), source=str(best))
        gait = gait_of(bp, limb_phases=gait.limb_phases, fallback=gait)
        k, b = sd_of(bp, gait_channels())
    if ph.has_gait():
        check_gait(ph, gait_space(base_gait), source=source, partial=True)
        gait = gait_of(ph, limb_phases=gait.limb_phases, fallback=gait)
    if ph.has_sd():
        check_sd(ph, sd_space(sw.k, sw.b), source=source, partial=True)
        chans = gait_channels()
        k = np.array([ph.k.get(c, k[i]) for i, c in enumerate(chans)])
        b = np.array([ph.b.get(c, b[i]) for i, c in enumerate(chans)])
    if not ph.has_gait() and not ph.has_sd():
        raise InputError("holds no statement", source=source)
    return Candidate(gait, k, b)
