"""`equigait export` and `equigait render` on run folders (model.xml + motion.npz)."""

from __future__ import annotations

import json

import imageio_ffmpeg

from equigait.anatomy.build import build_spec
from equigait.cli.main import main
from equigait.export.motion_io import save_run
from equigait.physics.model import build_mjcf, build_model

from .gltf_check import validate
from .horse_fixture import scripted_motion


def _herd(tmp_path):  # type: ignore[no-untyped-def]
    herd = tmp_path / "herd"
    for age in (180, 1460):
        spec = build_spec(age)
        save_run(herd / f"h{age}", build_mjcf(spec), scripted_motion(build_model(spec), f"h{age}"))
    return herd


def test_export_a_herd(tmp_path, capsys):
    herd = _herd(tmp_path)
    assert main(["export", str(herd), "--formats", "glb,csv"]) == 0
    manifest = json.loads((herd / "herd.json").read_text())
    assert [h["id"] for h in manifest["horses"]] == ["h1460", "h180"]
    for horse in manifest["horses"]:
        assert set(horse["files"]) == {"glb", "csv"}
        assert (herd / horse["files"]["glb"]).is_file()
        assert horse["speed_mps"] > 0 and "loop_closure_error" in horse


def test_exported_herd_passes_the_gltf_validator(tmp_path, capsys):
    # Its own test: a missing validator skips this check only, never the export or render ones.
    herd = _herd(tmp_path)
    assert main(["export", str(herd), "--formats", "glb"]) == 0
    manifest = json.loads((herd / "herd.json").read_text())
    for report in validate(*(herd / h["files"]["glb"] for h in manifest["horses"])):
        assert report["issues"]["numErrors"] == 0 and report["issues"]["numWarnings"] == 0


def test_render_a_run(tmp_path, capsys):
    herd = _herd(tmp_path)
    out = tmp_path / "w.mp4"
    args = [
        "render",
        str(herd / "h180"),
        "--out",
        str(out),
        "--width",
        "64",
        "--height",
        "48",
        "--seconds",
        "0.2",
    ]
    assert main(args) == 0
    assert imageio_ffmpeg.count_frames_and_secs(str(out))[0] == 6


def test_export_errors_are_one_line(tmp_path, capsys):
    assert main(["export", str(tmp_path)]) == 2
    assert "no run folders" in capsys.readouterr().err
    assert main(["export", str(tmp_path), "--formats", "glb,fbx"]) == 2
    assert "fbx" in capsys.readouterr().err
