"""Browser viewer of a herd: static three.js page (shipped in static/, works offline) and a local server."""

from equigait.viewer.manifest import MANIFEST_NAME, load_manifest, manifest_for_dir
from equigait.viewer.server import serve_viewer

__all__ = ["MANIFEST_NAME", "load_manifest", "manifest_for_dir", "serve_viewer"]
