"""Where a herd's horses stand: side by side in rows of at most 6, none overlapping, the herd centred."""

from __future__ import annotations

import json
import math
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from equigait.export.layout import ROW_GAP, ROW_SPACING, herd_layout, per_row, row_sizes

VIEWER_JS = Path(__file__).resolve().parents[2] / "src" / "equigait" / "viewer" / "static" / "viewer.js"
# (length, width) of a foal, an adult and a long narrow horse: the spacing scales with both.
SIZES = [(1.2, 0.45), (2.6, 0.75), (3.0, 0.3)]
COUNTS = list(range(1, 21)) + [31]


def _rows(places: list[tuple[float, float, float]]) -> dict[float, list[float]]:
    """x of each row -> the forward positions (z) of its horses."""
    rows: dict[float, list[float]] = {}
    for x, _, z in places:
        rows.setdefault(x, []).append(z)
    return rows


@pytest.mark.parametrize("length, width", SIZES)
@pytest.mark.parametrize("count", COUNTS)
def test_horses_stand_side_by_side_in_rows_without_overlapping(
    count: int, length: float, width: float
) -> None:
    places = herd_layout(count, length, width)
    assert len(places) == count
    assert all(y == 0.0 for _, y, _ in places)  # everyone on the ground
    # No two horses overlap: footprints (length along z, width along x) are apart in one axis, by
    # the promised gap in a row and by the promised spacing between rows.
    for i, a in enumerate(places):
        for b in places[i + 1 :]:
            dx, dz = abs(a[0] - b[0]), abs(a[2] - b[2])
            assert dz >= length * (1.0 + ROW_GAP) - 1e-6 or dx >= max(width * ROW_SPACING, 1.0) - 1e-6, (a, b)
            assert dz >= length or dx >= width  # the footprints' rectangles are disjoint
    # Rows: one up to 6 horses, then as few rows of at most 6 as the count allows, near-equal.
    rows = _rows(places)
    assert len(rows) == math.ceil(count / 6)
    sizes = [len(zs) for zs in rows.values()]
    assert max(sizes) <= 6 and max(sizes) - min(sizes) <= 1
    assert max(sizes) == per_row(count)
    assert sorted(sizes, reverse=True) == row_sizes(count) and sum(row_sizes(count)) == count
    # The herd is centred on the origin: its extent is symmetric along both axes.
    xs = [x for x, _, _ in places]
    zs = [z for _, _, z in places]
    assert min(xs) == pytest.approx(-max(xs), abs=1e-6)
    assert min(zs) == pytest.approx(-max(zs), abs=1e-6)


def test_more_than_six_horses_make_staggered_rows() -> None:
    places = herd_layout(12, 2.6, 0.75)
    rows = sorted(_rows(places).items())
    assert [len(zs) for _, zs in rows] == [6, 6]
    (_, front), (_, back) = rows
    # The second row is shifted half a place, so a raised camera sees between the first row's horses.
    step = 2.6 * (1.0 + ROW_GAP)
    assert all(abs((b - f) / step % 1.0 - 0.5) < 1e-6 for f in front for b in back)


def test_the_viewer_lays_the_herd_out_as_the_usd_stage_does() -> None:
    """viewer.js `herdLayout` (run by node) gives the same places as `herd_layout`."""
    if shutil.which("node") is None:
        pytest.skip("node not installed")
    source = VIEWER_JS.read_text(encoding="utf-8")
    match = re.search(r"^export function herdLayout\(.*?^\}$", source, flags=re.S | re.M)
    assert match, "herdLayout not found in viewer.js"
    cases = [(count, length, width) for count in COUNTS for length, width in SIZES]
    script = match.group(0).removeprefix("export ") + f"\nconsole.log(JSON.stringify({json.dumps(cases)}"
    script += ".map(([c, l, w]) => herdLayout(c, l, w))));"
    run = subprocess.run(["node", "-e", script], capture_output=True, text=True, check=True, timeout=30)
    for (count, length, width), js in zip(cases, json.loads(run.stdout), strict=True):
        py = herd_layout(count, length, width)
        assert len(js) == len(py)
        for a, b in zip(js, py, strict=True):
            assert a == pytest.approx(list(b), abs=1e-5), (count, length, width)
