"""Rewrite `data/walk_curves.csv` and `data/walk_seed.toml`: `python -m equigait.gait.make_seed`.

Run it after changing `walk_reconstruction.KEYFRAMES` or the seed settings in `seed`; the test
suite fails until the shipped files match.
"""

from __future__ import annotations

import sys

from equigait.gait.seed import curves_path, seed_path, seed_toml_text
from equigait.gait.walk_reconstruction import curves_csv_text


def main() -> int:
    csv_text = curves_csv_text()
    curves_path().write_text(csv_text, encoding="utf-8")
    seed_path().write_text(seed_toml_text(csv_text), encoding="utf-8")
    print(f"wrote {curves_path()} and {seed_path()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
