"""Speed of the exact-geometry layer (a script, not a test).

    .venv/bin/python benchmarks/geometry_speed.py [--poses 1000] [--repeat 7]

Scene: a 30 m x 20 m lot (nonconvex: one corner cut out) with 10 obstacles -- 8 parked-car boxes,
a nonconvex L-shaped curb and a triangle. Two pose sets of the same size: "typical" (95 % in
C_free, 5 % colliding -- a trajectory sweep or an OCP iterate) and "uniform" (uniform positions
and headings over the lot, about 70 % colliding, which stresses the exact-penetration branch:
one C-obstacle construction per colliding nonconvex pair and per pose leaving the nonconvex W).
Prints the median wall-clock time of each call.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

import numpy as np

from parkmind.geometry.clearance import clearance_matrix, clearances, signed_clearance
from parkmind.geometry.cspace import clearance_radius, in_cfree_many, translational_cobstacle
from parkmind.geometry.sdf import SignedDistanceField
from parkmind.scene.scene import Scene
from parkmind.scene.vehicle import vehicle_preset


def lot() -> Scene:
    corners = [(x, y) for x in (2.0, 5.0, 8.0, 20.0) for y in (0.5, 14.5)]
    boxes = [[[x, y], [x + 2.0, y], [x + 2.0, y + 4.8], [x, y + 4.8]] for x, y in corners]
    curb = [[12.0, 0.0], [17.0, 0.0], [17.0, 1.0], [13.0, 1.0], [13.0, 4.0], [12.0, 4.0]]
    triangle = [[24.0, 8.0], [27.0, 9.0], [25.0, 11.0]]
    return Scene.build(
        name="bench-lot",
        workspace=[[0, 0], [30, 0], [30, 14], [26, 14], [26, 20], [0, 20]],
        obstacles=[*boxes, curb, triangle],
        start=[15.0, 9.0, 0.0],
        goal=[15.0, 9.0, 0.0],
        vehicle=vehicle_preset("sedan"),
    )


def timed(fn, repeat: int) -> float:
    out = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t0)
    return statistics.median(out)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--poses", type=int, default=1000)
    ap.add_argument("--repeat", type=int, default=7)
    args = ap.parse_args()
    scene = lot()
    rng = np.random.default_rng(0)
    n = args.poses
    pool = np.c_[rng.uniform([0, 0], [30, 20], (20 * n, 2)), rng.uniform(-math.pi, math.pi, 20 * n)]
    ok = in_cfree_many(scene, pool)
    n_bad = n // 20
    sets = {"typical": np.vstack([pool[ok][: n - n_bad], pool[~ok][:n_bad]]), "uniform": pool[:n]}
    clearance_matrix(scene, pool[:5])  # warm the per-scene cache
    print(f"scene {scene.name}: {len(scene.obstacles)} obstacles, nonconvex workspace and curb")
    rows = []
    for name, poses in sets.items():
        mat = clearance_matrix(scene, poses)
        n_pen = int((mat[:, :-1] <= 0).sum() + (mat[:, -1] < 0).sum())
        print(f"  {name}: {n} poses, {in_cfree_many(scene, poses).sum()} in C_free, {n_pen} penetrating pairs")
        rows += [
            (f"in_cfree_many ({name}, {n})", lambda p=poses: in_cfree_many(scene, p), n),
            (f"clearance_matrix ({name}, {n})", lambda p=poses: clearance_matrix(scene, p), n),
            (f"clearances ({name}, {n})", lambda p=poses: clearances(scene, p), n),
        ]
    poses = sets["typical"][::10][:100]
    rows += [
        ("signed_clearance (100 typical, loop)", lambda: [signed_clearance(scene, p) for p in poses], 100),
        ("clearance_radius (100 typical, loop)", lambda: [clearance_radius(scene, p) for p in poses], 100),
        ("translational_cobstacle (full scene)", lambda: translational_cobstacle(scene, 0.3), 1),
        ("SignedDistanceField.from_scene (0.05 m)", lambda: SignedDistanceField.from_scene(scene, 0.05), 1),
    ]
    for label, fn, count in rows:
        t = timed(fn, args.repeat)
        per = f"  ({1e3 * t / count:.3f} ms each)" if count > 1 else ""
        print(f"{label:42s} {1e3 * t:8.2f} ms{per}")


if __name__ == "__main__":
    main()
