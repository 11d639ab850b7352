"""Copy the parts of three.js the viewer uses from node_modules into viewer/static/vendor/three.

The viewer ships these files so it works offline, with no CDN. Re-run after changing the `three`
version in package.json:  npm install && python -m equigait.viewer.vendor
"""

from __future__ import annotations

import json
import shutil
import sys
from pathlib import Path

FILES = (
    "LICENSE",
    "build/three.module.js",
    "build/three.core.js",
    "examples/jsm/loaders/GLTFLoader.js",
    "examples/jsm/utils/BufferGeometryUtils.js",
    "examples/jsm/utils/SkeletonUtils.js",
    "examples/jsm/controls/OrbitControls.js",
)
VENDOR_DIR = Path(__file__).parent / "static" / "vendor" / "three"


def vendor_three(node_modules: Path, dest: Path = VENDOR_DIR) -> str:
    """Copy FILES from node_modules/three to dest; returns the three.js version copied."""
    src = node_modules / "three"
    version = str(json.loads((src / "package.json").read_text())["version"])
    for rel in FILES:
        (dest / rel).parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(src / rel, dest / rel)
    (dest / "VERSION").write_text(version + "\n")
    return version


if __name__ == "__main__":
    root = Path(sys.argv[1]) if len(sys.argv) > 1 else Path.cwd() / "node_modules"
    print(f"vendored three.js {vendor_three(root)} into {VENDOR_DIR}")
