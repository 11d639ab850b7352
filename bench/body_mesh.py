"""How long the horse-shaped skin mesh takes per horse (export/body_mesh.horse_skin_mesh).

    python bench/body_mesh.py [--ages 120,365,1460] [--limit-s 4.0]

Prints seconds, triangles and vertices per horse; the last line reads
`body_mesh_within_limit=<n>/<total>` (a horse over --limit-s fails it: a herd exports many horses,
so the mesh should stay around a second on a 2-core machine). The speed target lives here, not in
the tests (tests/export/test_body_mesh.py checks the mesh itself).
"""

from __future__ import annotations

import argparse
import time

from equigait.anatomy import build_spec
from equigait.export.body_mesh import horse_skin_mesh
from equigait.export.skeleton import skeleton_from_model
from equigait.physics.model import build_model


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--ages", default="120,365,1460")
    ap.add_argument("--limit-s", type=float, default=4.0)
    args = ap.parse_args()
    ages = [float(a) for a in args.ages.split(",")]
    ok = 0
    for age in ages:
        model = build_model(build_spec(age))
        skeleton = skeleton_from_model(model)
        t0 = time.perf_counter()
        skin = horse_skin_mesh(model, skeleton)
        s = time.perf_counter() - t0
        ok += s < args.limit_s
        print(f"age {age:g} d: {s:.2f} s, {len(skin.indices)} triangles, {len(skin.positions)} vertices")
    print(f"body_mesh_within_limit={ok}/{len(ages)}")


if __name__ == "__main__":
    main()
