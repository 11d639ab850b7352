"""A local web server for the viewer: the static viewer at `/`, the herd folder at `/herd/`.

Bound to 127.0.0.1 only; directory listings are off and paths cannot climb out of the two
folders. A folder without herd.json gets one made on the fly (see `manifest.manifest_for_dir`).
"""

from __future__ import annotations

import json
import posixpath
import threading
import urllib.parse
from http.server import SimpleHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from typing import Any

from equigait.errors import InputError
from equigait.viewer.manifest import MANIFEST_NAME, manifest_of

STATIC_DIR = Path(__file__).parent / "static"
HERD_PREFIX = "/herd"
HOST = "127.0.0.1"


class _Handler(SimpleHTTPRequestHandler):
    herd_dir: Path
    manifest_bytes: bytes | None  # set when the manifest is generated rather than a file
    # Keep-alive (every response has a Content-Length): one connection per file made Chromium report
    # more of the parallel .glb fetches as aborted (net::ERR_ABORTED), though the files all loaded.
    protocol_version = "HTTP/1.1"

    extensions_map = {
        **SimpleHTTPRequestHandler.extensions_map,
        ".js": "text/javascript",
        ".json": "application/json",
        ".glb": "model/gltf-binary",
        ".bvh": "text/plain",
        ".csv": "text/csv",
    }

    def translate_path(self, path: str) -> str:
        path = posixpath.normpath(urllib.parse.unquote(urllib.parse.urlsplit(path).path))
        base = STATIC_DIR
        if path == HERD_PREFIX or path.startswith(HERD_PREFIX + "/"):
            base, path = self.herd_dir, path[len(HERD_PREFIX) :]
        parts = [p for p in path.split("/") if p not in ("", ".", "..")]
        return str(base.joinpath(*parts))

    def do_GET(self) -> None:
        if (
            self.manifest_bytes is not None
            and urllib.parse.urlsplit(self.path).path == f"{HERD_PREFIX}/{MANIFEST_NAME}"
        ):
            self.send_response(200)
            self.send_header("Content-Type", "application/json")
            self.send_header("Content-Length", str(len(self.manifest_bytes)))
            self.end_headers()
            self.wfile.write(self.manifest_bytes)
            return
        super().do_GET()

    def list_directory(self, path: str | Any) -> None:
        self.send_error(404, "directory listing is off")
        return None

    def end_headers(self) -> None:
        # Re-exported files keep their names: never let the browser show a stale horse.
        self.send_header("Cache-Control", "no-store")
        super().end_headers()

    def log_message(self, format: str, *args: Any) -> None:
        pass


def serve_viewer(herd_dir: str | Path, port: int = 0) -> tuple[str, ThreadingHTTPServer]:
    """Serve the viewer for herd_dir on 127.0.0.1:port (0: any free port) in a background thread.

    Returns the page URL and the server; call `server.shutdown()` and `server.server_close()` to stop.
    """
    herd = Path(herd_dir).resolve()
    if not herd.is_dir():
        raise InputError("not a folder", source=str(herd_dir))
    manifest, from_file = manifest_of(herd)
    handler = type(
        "ViewerHandler",
        (_Handler,),
        {"herd_dir": herd, "manifest_bytes": None if from_file else json.dumps(manifest).encode()},
    )
    try:
        server = ThreadingHTTPServer((HOST, port), handler)
    except OSError as exc:
        raise InputError(f"--port {port}: cannot listen on {HOST}:{port} ({exc.strerror})") from exc
    server.daemon_threads = True
    threading.Thread(target=server.serve_forever, name="equigait-viewer", daemon=True).start()
    return f"http://{HOST}:{server.server_address[1]}/", server
