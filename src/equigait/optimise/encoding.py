"""The continuous box [0, 1]^n over a search space, for CMA-ES.

A point decodes to phenotype text, so CMA-ES candidates are scored by exactly the code path GE
phenotypes take. The box holds the continuous parameters of the grammars (period, offsets, seed
amplitudes and phases, k and b per channel); the added sine/cosine terms are structural choices that
a fixed-length continuous vector cannot express, so CMA-ES searches without them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from equigait.gait import Curve, Gait, Term
from equigait.optimise.phenotype import format_gait, format_sd
from equigait.optimise.space import GaitSpace, Grid, SDSpace


@dataclass(frozen=True)
class Box:
    gait: GaitSpace | None
    sd: SDSpace | None

    def _gait_grids(self) -> list[Grid]:
        if self.gait is None:
            return []
        grids = [self.gait.period]
        for cs in self.gait.channels:
            grids.append(cs.offset)
            for ts in cs.seed_terms:
                grids += [ts.amplitude, ts.phase]
        return grids

    def _sd_grids(self) -> list[Grid]:
        if self.sd is None:
            return []
        return [g for pair in zip(self.sd.k, self.sd.b, strict=True) for g in pair]

    @property
    def dimension(self) -> int:
        return len(self._gait_grids()) + len(self._sd_grids())

    def decode(self, u: np.ndarray) -> str:
        """Phenotype text of a point (clipped to the box)."""
        grids = self._gait_grids() + self._sd_grids()
        x = [float(g.from_unit(v)) for g, v in zip(grids, np.asarray(u, dtype=np.float64), strict=True)]
        parts = []
        i = 0
        if self.sd is not None:
            n_g = len(self._gait_grids())
            sd_vals = x[n_g:]
            parts.append(format_sd(np.array(sd_vals[0::2]), np.array(sd_vals[1::2]), self.sd.channels))
        if self.gait is not None:
            period = x[i]
            i += 1
            curves = {}
            for cs in self.gait.channels:
                off = x[i]
                i += 1
                terms = []
                for ts in cs.seed_terms:
                    terms.append(Term(x[i], ts.harmonic, x[i + 1], ts.kind))
                    i += 2
                curves[cs.channel] = Curve(off, tuple(terms))
            gait = Gait(period, curves, self.gait.limb_phases)
            parts.append(format_gait(gait, self.gait))
        return "\n".join(parts)

    def centre(self) -> np.ndarray:
        """The seed (gait) and swept (s-d) values: the middle of every range but the s-d ones."""
        vals = [g.to_unit((g.lo + g.hi) / 2) for g in self._gait_grids()]
        # The s-d grids run 0.5-1.25x the swept value: the swept value sits at 2/3 of the range.
        vals += [g.to_unit(g.lo / 0.5) for g in self._sd_grids()]
        return np.array(vals, dtype=np.float64)
