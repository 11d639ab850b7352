"""Checkpoint files: plain JSON, written atomically (temp file + fsync + os.replace); never pickle.

A checkpoint holds everything a resumed run needs to continue bit for bit: the generator's
`bit_generator.state` (a dict of ints), the population's genomes, validity and fitness, the
fitness cache, the best-so-far, and the statistics so far. Python's JSON writes floats with
`repr`, which reads back to the identical double.
"""

from __future__ import annotations

import hashlib
import json
import math
from pathlib import Path
from typing import Any

from equigait.errors import InputError
from equigait.ge.grammar import Grammar
from equigait.io import atomic_write_text  # re-exported: older callers import it from here

CHECKPOINT_NAME = "checkpoint.json"
FORMAT_VERSION = 1


def grammar_fingerprint(grammar: Grammar) -> str:
    """SHA-256 over the rules as parsed (names, symbols, kinds), independent of layout/comments."""
    h = hashlib.sha256()
    for r in grammar.rules:
        h.update(r.name.encode())
        for p in r.productions:
            h.update(b"\x01")
            for s in p.symbols:
                h.update(b"\x02N" if s.is_nt else b"\x02T")
                h.update(s.text.encode())
        h.update(b"\x00")
    return h.hexdigest()


def _jsonable(x: Any) -> Any:
    if isinstance(x, float) and not math.isfinite(x):
        return {"__float__": repr(x)}
    if isinstance(x, dict):
        return {k: _jsonable(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_jsonable(v) for v in x]
    return x


def _unjson(x: Any) -> Any:
    if isinstance(x, dict):
        if set(x) == {"__float__"}:
            return float(x["__float__"])
        return {k: _unjson(v) for k, v in x.items()}
    if isinstance(x, list):
        return [_unjson(v) for v in x]
    return x


def save_checkpoint(path: Path, state: dict[str, Any]) -> None:
    """Write `state` (plain data: dicts, lists, str, int, float, bool, None) atomically."""
    doc = {"format": "equigait-ge-checkpoint", "version": FORMAT_VERSION, **state}
    atomic_write_text(path, json.dumps(_jsonable(doc), allow_nan=False, separators=(",", ":")))


def load_checkpoint(path: Path) -> dict[str, Any]:
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise InputError(f"cannot read checkpoint: {exc.strerror or exc}", source=str(path)) from exc
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise InputError(f"checkpoint is not valid JSON: {exc}", source=str(path)) from exc
    if not isinstance(doc, dict) or doc.get("format") != "equigait-ge-checkpoint":
        raise InputError("not an equigait GE checkpoint", source=str(path))
    if doc.get("version") != FORMAT_VERSION:
        raise InputError(
            f"checkpoint version {doc.get('version')!r}, expected {FORMAT_VERSION}", source=str(path)
        )
    out: dict[str, Any] = _unjson(doc)
    return out
