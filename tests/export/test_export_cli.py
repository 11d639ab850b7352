"""`equigait export` and `equigait render` on run folders (model.xml + motion.npz)."""

from __future__ import annotations

import json

import imageio_ffmpeg
import numpy as np
import pytest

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
    spec = build_spec(365)
    save_run(tmp_path / "h", build_mjcf(spec), scripted_motion(build_model(spec), "h"))
    assert main(["export", str(tmp_path), "--fps", "29"]) == 2
    err = capsys.readouterr().err
    assert "--fps" in err and "24, 25, 30, 50, 60" in err and len(err.strip().splitlines()) == 1
    assert main(["export", str(tmp_path), "--mesh", "blob"]) == 2
    assert "--mesh" in capsys.readouterr().err
    assert main(["render", str(tmp_path / "h"), "--show", "ghost"]) == 2
    assert "--show" in capsys.readouterr().err


def test_export_at_24_fps_with_usd_and_render_the_skin(tmp_path, capsys):
    from pxr import Usd, UsdSkel

    herd = tmp_path / "herd"
    for age in (200, 2000):
        spec = build_spec(age)
        save_run(herd / f"h{age}", build_mjcf(spec), scripted_motion(build_model(spec), f"h{age}"))
    assert main(["export", str(herd), "--formats", "glb,usd,bvh", "--fps", "24"]) == 0
    manifest = json.loads((herd / "herd.json").read_text())
    for horse in manifest["horses"]:
        assert set(horse["files"]) == {"glb", "usd", "bvh", "bvh_root_motion"}
        bvh = (herd / horse["files"]["bvh"]).read_text()
        assert "Frame Time: 0.041666666666666664" in bvh  # 1/24 to the last bit
        _check_root_motion_bvh(bvh, herd / horse["files"]["bvh_root_motion"], horse)
    stage = Usd.Stage.Open(str(herd / "herd.usda"))
    placed = stage.GetDefaultPrim().GetAllChildren()
    assert sorted(p.GetName() for p in placed) == ["h200", "h2000"]
    assert all(p.IsA(UsdSkel.Root) for p in placed)
    assert stage.GetTimeCodesPerSecond() == 24
    for report in validate(*(herd / h["files"]["glb"] for h in manifest["horses"])):
        assert report["issues"]["numErrors"] == 0 and report["issues"]["numWarnings"] == 0

    assert (
        main(
            [
                "export",
                str(herd / "h200"),
                "--formats",
                "glb",
                "--mesh",
                "capsules",
                "--out",
                str(tmp_path / "c"),
            ]
        )
        == 0
    )
    assert (tmp_path / "c" / "h200.glb").is_file()

    frames = {}
    for show in ("physics", "skin", "both"):
        out = tmp_path / f"{show}.mp4"
        args = ["render", str(herd / "h200"), "--out", str(out), "--width", "96", "--height", "64"]
        assert main([*args, "--seconds", "0.1", "--show", show]) == 0
        reader = imageio_ffmpeg.read_frames(str(out))
        meta = next(reader)
        frames[show] = np.frombuffer(next(reader), np.uint8).reshape(meta["size"][1], meta["size"][0], 3)
        reader.close()
    # The skin hides the capsules and draws a different, bay-coloured horse.
    assert np.abs(frames["skin"].astype(float) - frames["physics"]).mean() > 1.0
    # Both: the skin and the capsules, so neither picture alone.
    for alone in ("physics", "skin"):
        assert np.abs(frames["both"].astype(float) - frames[alone]).mean() > 1.0, alone


def _bvh_table(text: str) -> tuple[list[str], np.ndarray]:
    head, motion = text.split("MOTION\n")
    lines = motion.strip().splitlines()
    return head.splitlines() + lines[:2], np.array([[float(v) for v in line.split()] for line in lines[2:]])


def _check_root_motion_bvh(in_place: str, path, horse: dict) -> None:
    """`<id>_root_motion.bvh`: the in-place take's skeleton and frames, the root advancing by a cycle's travel."""
    assert path.name == f"{horse['id']}_root_motion.bvh"
    head, table = _bvh_table(in_place)
    head_rm, table_rm = _bvh_table(path.read_text())
    assert head_rm == head  # same hierarchy, channels, frame count and Frame Time
    # Root channels: Xposition Yposition Zposition first (Y up). In place, the root ends where it
    # starts; with root motion it travels speed * period horizontally over the cycle.
    np.testing.assert_array_equal(table[-1], table[0])
    travel = np.linalg.norm(table_rm[-1, [0, 2]] - table_rm[0, [0, 2]])
    assert travel == pytest.approx(horse["speed_mps"] * horse["period_s"], rel=1e-3)
    assert travel > 0.1
    # The same take otherwise: root height, every rotation, the other bones' channels.
    np.testing.assert_allclose(table_rm[:, 1], table[:, 1], atol=1e-6)
    np.testing.assert_allclose(table_rm[:, 3:], table[:, 3:], atol=1e-6)
