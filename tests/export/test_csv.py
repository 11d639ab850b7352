"""CSV export: a row per frame, hinge angles in degrees, root position."""

from __future__ import annotations

import csv

import numpy as np

from equigait.anatomy import names
from equigait.export import export_csv


def test_csv_rows_are_the_motion_in_degrees(tmp_path, adult_model, adult_motion):
    path = export_csv(adult_model, adult_motion, tmp_path / "walk.csv")
    with path.open() as f:
        rows = list(csv.reader(f))
    header, body = rows[0], np.array(rows[1:], dtype=float)
    assert header[:4] == ["time_s", "root_x_m", "root_y_m", "root_z_m"]
    assert [h for h in header if h.endswith("_deg") and not h.startswith("root_")] == [
        f"{j}_deg" for j in names.joint_names()
    ]
    assert body.shape == (adult_motion.n_frames, len(header))
    np.testing.assert_allclose(body[:, 0], adult_motion.times, atol=1e-6)
    np.testing.assert_array_equal(body[0, 1:], body[-1, 1:])
    for j in names.joint_names():
        adr = adult_model.joint(j).qposadr[0]
        np.testing.assert_allclose(
            body[:, header.index(f"{j}_deg")], np.degrees(adult_motion.qpos[:, adr]), atol=1e-6
        )
    np.testing.assert_allclose(body[:, 1:4], adult_motion.qpos[:, :3], atol=1e-6)
