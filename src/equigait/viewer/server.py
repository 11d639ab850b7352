"""A local web server for the viewer: the static viewer at `/`, the herd's exported files at `/herd/`.

What it serves, and only that: the files of the viewer itself (`static/`), the herd manifest
(`/herd/herd.json`, a file or one made on the fly, see `manifest.manifest_for_dir`) and the files
the manifest lists (each horse's `files`: .glb, .bvh, .csv, .mp4). Every other path is 404, even
when it exists in the herd folder (a run folder also holds configs, checkpoints and logs).

Safety (the server runs on a user's machine while a browser visits other sites):
- bound to 127.0.0.1 only, and only requests whose `Host` is `localhost` or `127.0.0.1` (with any
  port) are answered: a page on another site that rebinds its DNS name to 127.0.0.1 sends its own
  name as Host and gets 403 (DNS rebinding);
- a path is resolved (symlinks followed) and must still lie inside its folder, so a link placed in
  the folder cannot reach /etc/passwd; `..`, NUL bytes and other malformed paths are refused with
  400 instead of raising in the handler thread;
- no directory listings.
"""

from __future__ import annotations

import json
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
ALLOWED_HOSTS = ("localhost", "127.0.0.1")
MAX_PORT = 65535


def host_allowed(header: str | None) -> bool:
    """Whether a Host header names this machine's loopback: `localhost` or `127.0.0.1`, port optional."""
    if not header:
        return False
    name, sep, port = header.strip().lower().rpartition(":")
    if not sep or name.endswith("]"):
        name, port = header.strip().lower(), ""
    if port and not port.isdigit():
        return False
    return name in ALLOWED_HOSTS


def _inside(path: Path, folder: Path) -> Path | None:
    """`path` with every symlink resolved, if it is a file inside `folder` (already resolved)."""
    try:
        real = path.resolve(strict=True)
    except (OSError, RuntimeError, ValueError):
        return None
    if not real.is_file() or not real.is_relative_to(folder):
        return None
    return real


def _listed_files(manifest: Any) -> set[str]:
    """The relative paths a manifest points at (each horse's `files` values)."""
    out: set[str] = set()
    horses = manifest.get("horses") if isinstance(manifest, dict) else None
    for horse in horses if isinstance(horses, list) else []:
        files = horse.get("files") if isinstance(horse, dict) else None
        for rel in files.values() if isinstance(files, dict) else []:
            if isinstance(rel, str):
                out.add(Path(rel).as_posix())
    return out


class _Handler(SimpleHTTPRequestHandler):
    herd_dir: Path  # resolved
    static_dir: Path  # resolved
    manifest_bytes: bytes | None  # set when the manifest is generated rather than a file
    listed: frozenset[str]  # the files of the manifest at start (a manifest file is re-read per request)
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

    def _herd_files(self) -> set[str]:
        # herd.json is rewritten while a herd runs: the horses done since the start are served too.
        if self.manifest_bytes is None:
            try:
                return _listed_files(json.loads((self.herd_dir / MANIFEST_NAME).read_text(encoding="utf-8")))
            except (OSError, ValueError):
                pass
        return set(self.listed)

    def _target(self) -> Path | None:
        """The file a GET/HEAD asks for, or None (the response has been sent)."""
        if not host_allowed(self.headers.get("Host")):
            self.send_error(403, "Host must be localhost or 127.0.0.1")
            return None
        raw = urllib.parse.urlsplit(self.path).path
        path = urllib.parse.unquote(raw, errors="strict") if "%" in raw else raw
        parts = path.split("/")
        if not path.startswith("/") or "\0" in path:
            self.send_error(400, "bad path")
            return None
        if any(p in (".", "..") or "\\" in p for p in parts):
            self.send_error(404, "not found")  # no climbing out, and no hint what lies outside
            return None
        rel = [p for p in parts if p]
        if rel[:1] == [HERD_PREFIX.strip("/")]:
            rel = rel[1:]
            name = "/".join(rel)
            if name == MANIFEST_NAME and self.manifest_bytes is not None:
                return Path(MANIFEST_NAME)  # generated, see do_GET
            if name != MANIFEST_NAME and name not in self._herd_files():
                self.send_error(404, "not an exported file of this herd")
                return None
            found = _inside(self.herd_dir.joinpath(*rel), self.herd_dir)
        else:
            found = _inside(self.static_dir.joinpath(*(rel or ["index.html"])), self.static_dir)
        if found is None:
            self.send_error(404, "not found")
        return found

    def _send(self, head_only: bool) -> None:
        try:
            target = self._target()
        except (UnicodeDecodeError, ValueError):
            self.send_error(400, "bad path")
            return
        if target is None:
            return
        if not target.is_absolute():  # the generated manifest
            body, ctype = self.manifest_bytes or b"", "application/json"
        else:
            try:
                body = target.read_bytes()
            except OSError:
                self.send_error(404, "not found")
                return
            ctype = self.guess_type(str(target))
        self.send_response(200)
        self.send_header("Content-Type", ctype)
        self.send_header("Content-Length", str(len(body)))
        self.end_headers()
        if not head_only:
            self.wfile.write(body)

    def do_GET(self) -> None:
        self._send(head_only=False)

    def do_HEAD(self) -> None:
        self._send(head_only=True)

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
    if isinstance(port, bool) or not isinstance(port, int) or not 0 <= port <= MAX_PORT:
        raise InputError(
            f"expected a port number in [0, {MAX_PORT}] (0: any free port), got {port}", source="port"
        )
    herd = Path(herd_dir).resolve()
    if not herd.is_dir():
        raise InputError("not a folder", source=str(herd_dir))
    manifest, from_file = manifest_of(herd)
    handler = type(
        "ViewerHandler",
        (_Handler,),
        {
            "herd_dir": herd,
            "static_dir": STATIC_DIR.resolve(),
            "manifest_bytes": None if from_file else json.dumps(manifest).encode(),
            "listed": frozenset(_listed_files(manifest)),
        },
    )
    try:
        server = ThreadingHTTPServer((HOST, port), handler)
    except OSError as exc:
        raise InputError(f"cannot listen on {HOST}:{port} ({exc.strerror})", source="port") from exc
    server.daemon_threads = True
    threading.Thread(target=server.serve_forever, name="equigait-viewer", daemon=True).start()
    return f"http://{HOST}:{server.server_address[1]}/", server
