"""The viewer's HTTP server against hostile requests: real HTTP to a real server on 127.0.0.1.

Each test builds a herd folder with a real exported horse (.glb from the real model) plus things
the server must not hand out: a run's other files, a symlink to a file outside the folder, a
manifest entry pointing through such a link.
"""

from __future__ import annotations

import http.client
import json
import os
from collections.abc import Iterator
from pathlib import Path

import pytest

from equigait.anatomy.build import build_spec
from equigait.errors import InputError
from equigait.export import export_all
from equigait.export.manifest_entry import manifest_entry
from equigait.physics.model import build_model
from equigait.viewer import serve_viewer
from equigait.viewer.server import host_allowed
from export.horse_fixture import scripted_motion


@pytest.fixture(scope="module")
def outside(tmp_path_factory: pytest.TempPathFactory) -> Path:
    secret = tmp_path_factory.mktemp("outside") / "secret.txt"
    secret.write_text("not for the browser\n")
    return secret


@pytest.fixture(scope="module")
def herd(tmp_path_factory: pytest.TempPathFactory, outside: Path) -> Path:
    d = tmp_path_factory.mktemp("herd")
    model = build_model(build_spec(540))
    motion = scripted_motion(model, "horse_540d")
    files = export_all(model, motion, d / "540", ["glb", "csv"])
    entry = manifest_entry(motion, files, d, mass_kg=float(model.body_subtreemass[1]))
    # A second "horse" whose .glb is a link to a file outside the folder.
    (d / "evil.glb").symlink_to(outside)
    evil = dict(entry, id="evil", files={"glb": "evil.glb"})
    (d / "herd.json").write_text(json.dumps({"horses": [entry, evil]}))
    (d / "540" / "config.json").write_text('{"private": true}\n')  # a run's own file: not exported
    (d / "passwd").symlink_to(outside)  # a link nobody listed
    (d / "540" / "link_dir").symlink_to(outside.parent, target_is_directory=True)
    return d


@pytest.fixture(scope="module")
def server(herd: Path) -> Iterator[tuple[int, dict]]:
    url, srv = serve_viewer(herd)
    port = int(url.rstrip("/").rsplit(":", 1)[1])
    try:
        yield port, json.loads((herd / "herd.json").read_text())
    finally:
        srv.shutdown()
        srv.server_close()


def _get(port: int, path: str, host: str | None = None) -> tuple[int, bytes]:
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
    try:
        conn.putrequest("GET", path, skip_host=True, skip_accept_encoding=True)
        conn.putheader("Host", host if host is not None else f"127.0.0.1:{port}")
        conn.endheaders()
        resp = conn.getresponse()
        return resp.status, resp.read()
    finally:
        conn.close()


def test_serves_the_viewer_and_the_exported_files(server: tuple[int, dict], herd: Path) -> None:
    port, manifest = server
    status, body = _get(port, "/")
    assert status == 200 and b"<html" in body.lower()
    status, body = _get(port, "/vendor/three/build/three.module.js")
    assert status == 200 and len(body) > 100_000
    status, body = _get(port, "/herd/herd.json")
    assert status == 200 and json.loads(body) == manifest
    for rel in manifest["horses"][0]["files"].values():
        status, body = _get(port, f"/herd/{rel}")
        assert status == 200 and body == (herd / rel).read_bytes()


def test_symlinks_out_of_the_folder_are_refused(server: tuple[int, dict], outside: Path) -> None:
    port, _ = server
    secret = outside.read_bytes()
    for path in ("/herd/evil.glb", "/herd/passwd", "/herd/540/link_dir/secret.txt"):
        status, body = _get(port, path)
        assert status == 404 and secret not in body, path


def test_only_listed_files_are_served(server: tuple[int, dict], herd: Path) -> None:
    port, _ = server
    assert (herd / "540" / "config.json").is_file()
    for path in ("/herd/540/config.json", "/herd/540/", "/herd/", "/vendor/", "/herd/540/horse_540d.bvh"):
        assert _get(port, path)[0] == 404, path


def test_climbing_out_is_refused(server: tuple[int, dict]) -> None:
    port, _ = server
    for path in (
        "/herd/../../../../etc/passwd",
        "/herd/%2e%2e/%2e%2e/etc/passwd",
        "/../../etc/passwd",
        "/%2e%2e/%2e%2e/etc/passwd",
        "/herd/540/..%2f..%2f..%2fetc/passwd",
    ):
        status, body = _get(port, path)
        assert status in (400, 404) and b"root:" not in body, path


def test_foreign_host_header_is_refused(server: tuple[int, dict]) -> None:
    """DNS rebinding: a page of evil.example whose name now resolves to 127.0.0.1 sends its own Host."""
    port, _ = server
    for host in ("evil.example", f"evil.example:{port}", "127.0.0.1.evil.example", "", "localhost.:80"):
        assert _get(port, "/herd/herd.json", host=host)[0] == 403, host
    for host in ("localhost", f"localhost:{port}", "127.0.0.1", f"127.0.0.1:{port}", "LOCALHOST"):
        assert _get(port, "/herd/herd.json", host=host)[0] == 200, host


def test_nul_byte_and_bad_escapes_do_not_kill_the_server(server: tuple[int, dict]) -> None:
    port, _ = server
    for path in ("/herd/herd.json%00", "/%00", "/herd/%00/x", "/index.html%00.png", "/herd/%ff%fe"):
        assert _get(port, path)[0] in (400, 404), path
    # The same connection-handling thread pool still answers.
    assert _get(port, "/herd/herd.json")[0] == 200
    assert _get(port, "/")[0] == 200


def test_host_check() -> None:
    assert host_allowed("localhost:8000") and host_allowed("127.0.0.1") and host_allowed("Localhost")
    assert not host_allowed(None) and not host_allowed("localhost:80x") and not host_allowed("[::1]:80")
    assert not host_allowed("example.com:8000") and not host_allowed("127.0.0.2")


@pytest.mark.parametrize("port", [-1, 65536, 99999])
def test_bad_port_names_the_field(tmp_path: Path, port: int) -> None:
    with pytest.raises(InputError, match=r"^port: expected a port number in \[0, 65535\]"):
        serve_viewer(tmp_path, port=port)


def test_a_manifest_rewritten_while_serving_is_followed(herd: Path, tmp_path: Path) -> None:
    """herd.json grows while a herd runs: a horse listed later is served, one dropped is not."""
    d = tmp_path / "h"
    d.mkdir()
    src = json.loads((herd / "herd.json").read_text())["horses"][0]
    for rel in src["files"].values():
        (d / rel).parent.mkdir(parents=True, exist_ok=True)
        (d / rel).write_bytes((herd / rel).read_bytes())
    (d / "herd.json").write_text(json.dumps({"horses": [dict(src, files={"glb": src["files"]["glb"]})]}))
    url, srv = serve_viewer(d)
    port = int(url.rstrip("/").rsplit(":", 1)[1])
    try:
        assert _get(port, f"/herd/{src['files']['csv']}")[0] == 404
        (d / "herd.json").write_text(json.dumps({"horses": [src]}))
        assert _get(port, f"/herd/{src['files']['csv']}")[0] == 200
    finally:
        srv.shutdown()
        srv.server_close()
    assert os.path.exists(d / src["files"]["csv"])
