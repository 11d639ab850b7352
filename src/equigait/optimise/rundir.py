"""The run directory of one optimisation: its layout, and the state a resumed run reads back.

config.json              the run's OptimiseConfig (a rerun must match it)
calibration_sha256.json  the fingerprint of the calibration it began from (a rerun must match it)
sweep.json               the s-d range sweep
grammars/<phase>.bnf     the grammars as written (a user may edit them before a (re)start)
phases/<i>_<name>/       one search each: its checkpoint or log, stats.csv, archive.jsonl,
                         phase.json (written when it is done), selection.json (last phase)
stats.csv, result.json, best_*.toml, best_phenotype.txt, fitness.png   the outputs
.lock                    held while a command works on the run (`equigait.jobs.exclusive_dir`)
"""

from __future__ import annotations

import csv
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from equigait.errors import InputError
from equigait.ge import parse_grammar
from equigait.ge.stats import STATS_COLUMNS
from equigait.io import atomic_write_text, jsonable, read_json, write_json
from equigait.optimise.config import OptimiseConfig, without_defaults
from equigait.optimise.sweep import SweepResult

CALIBRATION_FILE = "calibration_sha256.json"


def check_started_fitness(config_path: Path, wanted: OptimiseConfig, *, whole: str, remedy: str) -> None:
    """Refuse a started run whose recorded fitness weights are not the ones `wanted` gives it.

    A herd or an experiment without `--fitness` runs on the documented defaults, which its own
    record does not hold: resumed after a release that changed them, its runs not yet started
    would score on the new weights and the finished ones on the old, one `whole` ("herd",
    "design") mixing two fitness functions. A run's config.json holds the weights it began with.
    No config.json, or one that is not a run's: nothing to check (the pipeline refuses the latter
    itself, as a failed run). `remedy` ends the one-line refusal: what the user can do."""
    if not config_path.exists():
        return
    try:
        started = OptimiseConfig.from_json(read_json(config_path), source=str(config_path))
    except InputError:
        return
    for table in ("gait_fitness", "sd_fitness"):
        was, now = asdict(getattr(started, table)), asdict(getattr(wanted, table))
        keys = [k for k in was if was[k] != now.get(k)]
        if keys:
            raise InputError(
                f"{table}.{keys[0]}: this run was started with {was[keys[0]]!r}, this {whole} gives "
                f"{now.get(keys[0])!r} (the defaults changed since?); {remedy}",
                source=str(config_path),
            )


@dataclass(frozen=True)
class PhaseOutcome:
    name: str
    mode: str
    best_phenotype: str
    best_fitness: float
    evaluations: int
    cache_hits: int
    wall_s: float  # the search's generations, summed over every segment of a resumed run


class RunDir:
    def __init__(self, root: str | Path) -> None:
        self.root = Path(root)
        self.grammars = self.root / "grammars"

    def file(self, name: str) -> Path:
        return self.root / name

    def phase_dir(self, index: int, name: str) -> Path:
        return self.root / "phases" / f"{index}_{name}"

    # ------------------------------------------------------------------ config
    def prepare(self, config: OptimiseConfig, *, calibration: str) -> None:
        """Create the folder (or check it is writable) and its config.json and calibration_sha256.json, or
        check that those there describe this run (`calibration`: calibration_fingerprint of the base
        range and base gait it runs from); grammars already there must parse. All before any
        simulation starts."""
        try:
            self.root.mkdir(parents=True, exist_ok=True)
            probe = self.root / ".write-test"
            probe.write_text("")
            probe.unlink()
        except OSError as exc:
            raise InputError(
                f"output directory is not writable: {exc.strerror}", source=str(self.root)
            ) from None
        path = self.file("config.json")
        if path.exists():
            old = read_json(path)
            new = jsonable(config.to_json())
            stored = without_defaults(old) if isinstance(old, dict) else None
            if stored != new:
                differ = (
                    [] if stored is None else sorted(k for k in stored | new if stored.get(k) != new.get(k))
                )
                what = f" ({', '.join(differ[:3])} differ)" if differ else ""
                raise InputError(
                    f"holds a run with another configuration{what}; resume it with the same options or use "
                    "another --out",
                    source=str(self.root),
                )
        else:
            write_json(path, config.to_json())
        self._check_calibration(calibration)
        for g in sorted(self.grammars.glob("*.bnf")) if self.grammars.is_dir() else []:
            try:
                text = g.read_text(encoding="utf-8")
            except UnicodeDecodeError:
                raise InputError("is not UTF-8 text", source=str(g)) from None
            parse_grammar(text, source=str(g))

    def _check_calibration(self, fingerprint: str) -> None:
        path = self.file(CALIBRATION_FILE)
        if not path.exists():
            # a new run, or one begun before 2026-12-23, when folders did not record it: such a run
            # resumes on the calibration installed now (README, "Commands")
            write_json(path, {"sha256": fingerprint})
            return
        doc = read_json(path)
        recorded = doc.get("sha256") if isinstance(doc, dict) else None
        if not isinstance(recorded, str):
            raise InputError('expected {"sha256": "<hex>"}', source=str(path))
        if recorded != fingerprint:
            raise InputError(
                f"holds a run begun from another calibration (s-d base range or base gait, sha256 "
                f"{recorded[:12]}, now {fingerprint[:12]}); resume it with the calibration it began "
                "from (--calibration) or use another --out",
                source=str(self.root),
            )

    def config(self) -> OptimiseConfig:
        path = self.file("config.json")
        if not path.is_file():
            raise InputError("not a run directory (no config.json)", source=str(self.root))
        doc = read_json(path)
        if not isinstance(doc, dict):
            raise InputError("is not a run configuration (expected a JSON object)", source=str(path))
        return OptimiseConfig.from_json(doc, source=str(path))

    # ------------------------------------------------------------------ steps
    def sweep(self, name: str = "sweep.json") -> SweepResult | None:
        path = self.file(name)
        if not path.exists():
            return None
        try:
            return SweepResult.from_json(read_json(path))
        except (KeyError, TypeError, ValueError):
            raise InputError("is not an s-d sweep result", source=str(path)) from None

    def grammar(self, name: str, written: str) -> tuple[str, Path]:
        """The phase's grammar: the file if it exists (the user may have edited it: it is theirs
        now), else `written`, saved."""
        self.grammars.mkdir(parents=True, exist_ok=True)
        path = self.grammars / f"{name}.bnf"
        if path.exists():
            return path.read_text(encoding="utf-8"), path
        atomic_write_text(path, written)
        return written, path

    def outcome(self, index: int, name: str) -> PhaseOutcome | None:
        path = self.phase_dir(index, name) / "phase.json"
        return PhaseOutcome(**read_json(path)) if path.exists() else None

    def write_outcome(self, index: int, o: PhaseOutcome) -> None:
        write_json(self.phase_dir(index, o.name) / "phase.json", asdict(o))

    def selection(self, index: int, name: str) -> dict[str, Any] | None:
        path = self.phase_dir(index, name) / "selection.json"
        return dict(read_json(path)) if path.exists() else None

    def write_selection(self, index: int, name: str, doc: Mapping[str, Any]) -> None:
        write_json(self.phase_dir(index, name) / "selection.json", doc)

    # ------------------------------------------------------------------ outputs
    def write_stats(self, outcomes: Sequence[PhaseOutcome]) -> list[dict[str, Any]]:
        """stats.csv of the run: every phase's rows, with a run-wide step; returns the rows."""
        rows: list[dict[str, Any]] = []
        offset = 0
        for index, o in enumerate(outcomes):
            phase_rows = stats_rows(self.phase_dir(index, o.name) / "stats.csv")
            for r in phase_rows:
                rows.append({"phase": o.name, "mode": o.mode, "step": offset + int(r["generation"]), **r})
            offset += len(phase_rows)
        cols = ["phase", "mode", "step", *STATS_COLUMNS]
        lines = [",".join(cols)] + [",".join(str(r[c]) for c in cols) for r in rows]
        atomic_write_text(self.file("stats.csv"), "\n".join(lines) + "\n")
        return rows


def stats_rows(path: Path) -> list[Mapping[str, str]]:
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))
