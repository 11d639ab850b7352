"""Compare the fitness values of two sets of pipeline runs (stats.csv, result.json, selection.json).

    python scripts/compare_runs.py REF_DIR NEW_DIR

Each of REF_DIR and NEW_DIR holds one folder per run (as `scripts/small_runs.py OUT` writes them);
wall times and the accounting fields that a change may add are ignored, every fitness value and
phenotype must be identical (bit for bit: compared as the text the run wrote). Exit 1 on a difference.
"""

from __future__ import annotations

import csv
import json
import sys
from pathlib import Path

from equigait.optimise.reporting import result_field

STATS_FIELDS = ("best", "mean", "std", "invalids", "unique_phenotypes", "mean_used_codons")
RESULT_FIELDS = (
    "best_fitness", "gait_fitness", "sd_fitness", "combined_fitness", "base_gait_fitness",
    "walk_seed_fitness", "metrics", "validation", "sweep_best_multipliers",
)  # fmt: skip


def _field(result: dict[str, object], key: str) -> object:
    """The field under its current name or, in a run written before the rename, its old one
    (`equigait.optimise.reporting.RENAMED_RESULT_KEYS`), so an old REF_DIR compares with a new run."""
    try:
        return result_field(result, key)
    except KeyError:
        return None


def _stats(path: Path) -> list[tuple[str, ...]]:
    with open(path, newline="", encoding="utf-8") as fh:
        return [tuple(r[c] for c in ("phase", "step", *STATS_FIELDS)) for r in csv.DictReader(fh)]


def compare(ref: Path, new: Path, *, skip_stats_of: tuple[str, ...] = ()) -> list[str]:
    diffs: list[str] = []
    for run in sorted(p.name for p in ref.iterdir() if p.is_dir()):
        a, b = ref / run, new / run
        if not (b / "result.json").exists():
            diffs.append(f"{run}: no result.json in {b}")
            continue
        ra, rb = (json.loads((d / "result.json").read_text()) for d in (a, b))
        for k in RESULT_FIELDS:
            va, vb = _field(ra, k), _field(rb, k)
            if va != vb:
                diffs.append(f"{run}: result.json {k}: {str(va)[:60]} != {str(vb)[:60]}")
        pa = [(p["name"], p["best_phenotype"], p["best_fitness"]) for p in ra["phases"]]
        pb = [(p["name"], p["best_phenotype"], p["best_fitness"]) for p in rb["phases"]]
        if pa != pb:
            diffs.append(f"{run}: phases differ")
        sa, sb = ra.get("selection") or {}, rb.get("selection") or {}
        if (sa.get("candidates"), sa.get("chosen_rank")) != (sb.get("candidates"), sb.get("chosen_rank")):
            diffs.append(f"{run}: selection differs")
        if run not in skip_stats_of and _stats(a / "stats.csv") != _stats(b / "stats.csv"):
            diffs.append(f"{run}: stats.csv fitness columns differ")
        for name in ("best_gait.toml", "best_sd.toml", "best_phenotype.txt"):
            if (a / name).read_bytes() != (b / name).read_bytes():
                diffs.append(f"{run}: {name} differs")
    return diffs


if __name__ == "__main__":
    found = compare(Path(sys.argv[1]), Path(sys.argv[2]))
    print("\n".join(found) or "identical")
    sys.exit(1 if found else 0)
