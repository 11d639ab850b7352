"""`equigait export`, `equigait view`, `equigait render`: deliver a walk as files, a web page, a video.

A run folder holds `model.xml` and `motion.npz` (see `equigait.export.motion_io`); a herd folder
holds run folders, and `export` writes its `herd.json` for the viewer.
"""

from __future__ import annotations

import json
import threading
from pathlib import Path
from typing import Annotated

import typer

from equigait import limits
from equigait.cli.checks import flag_errors, writable_dir, writable_file
from equigait.errors import InputError
from equigait.io import write_json


def export(
    run_or_herd_dir: Annotated[
        Path, typer.Argument(help="A run folder (model.xml + motion.npz) or a folder of them.")
    ],
    formats: Annotated[
        str, typer.Option("--formats", help="Comma list of glb, usd, bvh, csv, mp4.")
    ] = "glb,bvh,csv",
    out: Annotated[
        Path | None, typer.Option("--out", help="Write files here (default: each run's own folder).")
    ] = None,
    fps: Annotated[
        int,
        typer.Option("--fps", help="Frame rate of every file: 24, 25, 30, 50 or 60 (keys on whole frames)."),
    ] = 30,
    mesh: Annotated[
        str,
        typer.Option(
            "--mesh", help="Skinned mesh: horse (smooth surface) or capsules (the physics preview)."
        ),
    ] = "horse",
) -> None:
    """Export every run's walk cycle (glTF .glb, USD, BVH, CSV, MP4) and write herd.json for `equigait view`.

    With usd, herd.usda (next to herd.json) references every horse's .usd, side by side in rows.
    """
    from equigait.export import export_all, parse_formats
    from equigait.export.layout import footprint
    from equigait.export.manifest_entry import manifest_entry
    from equigait.export.motion import check_fps, retime
    from equigait.export.motion_io import find_runs, load_run
    from equigait.viewer.manifest import MANIFEST_NAME

    wanted = parse_formats(formats)
    rate = check_fps(fps)
    if out is not None:
        writable_dir(out)
    runs = find_runs(run_or_herd_dir)
    if not runs:
        raise InputError("no run folders (model.xml + motion.npz) found", source=str(run_or_herd_dir))
    manifest_dir = out if out is not None else run_or_herd_dir
    entries = []
    usd_horses: list[tuple[str, Path, tuple[float, float]]] = []
    for run in runs:
        model, motion = load_run(run)
        motion = retime(model, motion, rate)  # the manifest then reports the exported clip's period
        target = run if out is None else out / run.relative_to(run_or_herd_dir)
        files = export_all(model, motion, target, wanted, fps=rate, mesh=mesh)
        for fmt, path in files.items():
            typer.echo(f"{fmt}\t{path}")
        if "glb" in files:
            entries.append(manifest_entry(motion, files, manifest_dir))
        if "usd" in files:
            usd_horses.append((motion.horse_id, files["usd"], footprint(model)))
    if usd_horses:
        from equigait.export.usd import write_herd_usda  # usd-core is slow to load: only when asked for

        stage = write_herd_usda(usd_horses, manifest_dir, rate)
        typer.echo(f"usd herd\t{stage}")
    existing = manifest_dir / MANIFEST_NAME
    if entries and _is_herd_manifest(existing):
        # `equigait herd` wrote a richer manifest that already points at these files: keep it.
        typer.echo(f"manifest\t{existing} (kept: written by equigait herd)")
    elif entries:
        manifest_dir.mkdir(parents=True, exist_ok=True)
        write_json(existing, {"horses": entries}, indent=1)
        typer.echo(f"manifest\t{existing}")


def _is_herd_manifest(path: Path) -> bool:
    from equigait.herd.run import MANIFEST_FORMAT

    try:
        return json.loads(path.read_text(encoding="utf-8")).get("format") == MANIFEST_FORMAT
    except (OSError, ValueError, AttributeError):
        return False


def view(
    herd_dir: Annotated[Path, typer.Argument(help="A herd folder (herd.json) or a folder with .glb files.")],
    port: Annotated[int, typer.Option("--port", help="Port on 127.0.0.1 (0: any free port).")] = 0,
) -> None:
    """Serve the browser viewer of a herd on 127.0.0.1 and print its URL; Ctrl-C stops it."""
    from equigait.viewer import serve_viewer

    with flag_errors({"port": "--port"}):
        url, server = serve_viewer(herd_dir, port=port)
    typer.echo(url)
    try:
        threading.Event().wait()
    except KeyboardInterrupt:
        pass
    finally:
        server.shutdown()
        server.server_close()


def render(
    run_dir: Annotated[Path, typer.Argument(help="A run folder (model.xml + motion.npz).")],
    out: Annotated[Path, typer.Option("--out", help="MP4 file to write.")] = Path("walk.mp4"),
    width: Annotated[int, typer.Option("--width", help="Frame width in pixels (even).")] = 640,
    height: Annotated[int, typer.Option("--height", help="Frame height in pixels (even).")] = 480,
    seconds: Annotated[
        float | None, typer.Option("--seconds", help="Length in seconds (default: two gait cycles).")
    ] = None,
    fps: Annotated[float, typer.Option("--fps", help="Frames per second.")] = 30.0,
    show: Annotated[
        str,
        typer.Option(
            "--show",
            help="What to draw: physics (the simulated capsules), skin (the exported skinned horse) or both.",
        ),
    ] = "physics",
) -> None:
    """Render the run's horse walking (camera tracking the trunk) to an MP4 video."""
    import mujoco

    from equigait.export.motion_io import MODEL_FILE, load_run
    from equigait.export.skin_model import model_with_skin
    from equigait.export.video import render_video

    for flag, size in (("--width", width), ("--height", height)):
        limits.check_count(size, 16, limits.MAX_VIDEO_PIXELS, field=flag)
    limits.check_range(fps, 1.0, limits.MAX_FPS, field="--fps", unit=" frames/s")
    if seconds is not None:
        limits.check_range(seconds, 1e-3, limits.MAX_VIDEO_SECONDS, field="--seconds", unit=" s")
    writable_file(out)
    model, motion = load_run(run_dir)
    if show != "physics":
        model = model_with_skin(mujoco.MjSpec.from_file(str(run_dir / MODEL_FILE)), model, show)
    typer.echo(render_video(model, motion, out, width=width, height=height, seconds=seconds, fps=fps))


def register(app: typer.Typer) -> None:
    app.command("export")(export)
    app.command("view")(view)
    app.command("render")(render)
