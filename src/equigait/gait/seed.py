"""The shipped walk seed gait: `data/walk_curves.csv` Fourier-fitted into `data/walk_seed.toml`.

Regenerate both after changing the reconstruction with `python -m equigait.gait.make_seed`.

Seed settings: amplitude threshold 1 deg (keeps 1-5 harmonics per joint with reconstruction RMS
under 1 deg, so the grammar's seed triples stay few); period 1.15 s [ESTIMATE], the stride
duration lambda / v of a warmblood walking at 1.6 m/s with hip height 1.30 m (Fr 0.20,
lambda = 2.3 Fr^0.3 h = 1.85 m; equine-data.md "Gaps" item 4); walk limb phases LH 0, LF 0.25,
RH 0.5, RF 0.75.
"""

from __future__ import annotations

from pathlib import Path

from equigait.gait.fourier import FitResult, fit_samples, parse_curves_csv
from equigait.gait.io import gait_from_toml, gait_to_toml
from equigait.gait.model import Gait
from equigait.io import data_path

SEED_THRESHOLD_DEG = 1.0
SEED_PERIOD_S = 1.15
SEED_NAME = "walk_seed"

SEED_HEADER = f"""\
Walk seed gait [ESTIMATE]: equigait.gait.seed Fourier-fitted data/walk_curves.csv, a
RECONSTRUCTION of warmblood walk joint-angle curves from published ranges and timings (see
walk_curves.md), not measured data. Amplitude threshold {SEED_THRESHOLD_DEG} deg.
period_s {SEED_PERIOD_S} s [ESTIMATE]: stride duration at 1.6 m/s, hip height 1.30 m, Fr 0.20,
lambda = 2.3 Fr^0.3 h = 1.85 m (equine-data.md Gaps item 4). Limb phases: walk, LH 0 LF 0.25 RH 0.5 RF 0.75.
Angles: degrees from square standing, q > 0 flexion (protraction for shoulder/hip, lowering for neck/head).
Regenerate with: python -m equigait.gait.make_seed"""


def _data(name: str) -> Path:
    return data_path(name)


def curves_path() -> Path:
    """Path of the shipped reconstructed walk curves CSV."""
    return Path(str(_data("walk_curves.csv")))


def seed_path() -> Path:
    return Path(str(_data("walk_seed.toml")))


def seed_gait() -> Gait:
    """The shipped walk seed gait."""
    return gait_from_toml(_data("walk_seed.toml").read_text(encoding="utf-8"), "equigait/data/walk_seed.toml")


def fit_seed(curves_csv_text: str | None = None) -> FitResult:
    """Fit the seed from the shipped (or the given) curves CSV text with the seed settings."""
    text = (
        _data("walk_curves.csv").read_text(encoding="utf-8") if curves_csv_text is None else curves_csv_text
    )
    samples = parse_curves_csv(text, "equigait/data/walk_curves.csv")
    return fit_samples(samples, threshold_deg=SEED_THRESHOLD_DEG, period_s=SEED_PERIOD_S, name=SEED_NAME)


def seed_toml_text(curves_csv_text: str | None = None) -> str:
    return gait_to_toml(fit_seed(curves_csv_text).gait, header=SEED_HEADER)
