"""Generating the training suite of the offline loop: seeded samples, each kept only with a
feasibility certificate.

:func:`generate_training` draws :func:`parkmind.scene.builtin.training.sample_training`, builds
each scene with its family's generator (a sample whose start or goal collides, or whose
geometry the generator rejects, is dropped with the reason) and certifies it with the first
``tiers`` rungs of :func:`parkmind.bench.certify.certify_ladder` (default Hybrid A*, then the
fine lattice): a scene no planner of the project solves is no training scene. The manifest
(format ``parkmind-training/1``) lists the kept instances with the tier that certified them and
its gear changes, and the dropped ones with why. ``parkmind scenes generate`` runs it;
the manifest that ships is :data:`parkmind.scene.builtin.training.TRAINING_MANIFEST`.
"""

from __future__ import annotations

import time
from concurrent.futures import ProcessPoolExecutor
from typing import Callable

from parkmind.scene.builtin.training import DEFAULT_COUNT, DEFAULT_SEED, TRAINING_FORMAT, sample_training

CERTIFY_TIERS = 2  # [-] rungs of the certification ladder tried: ha-default, ha-fine
CERTIFY_BUDGET = 60.0  # [s] budget of the ha-fine rung per sample


def _certify(sample: tuple[str, str, dict], tiers: int, budget: float) -> dict:
    from parkmind.bench.certify import certify_ladder, certify_scene, geometry_hash
    from parkmind.errors import ParkmindError
    from parkmind.scene.builtin import FAMILIES

    name, family, params = sample
    t0 = time.perf_counter()
    try:
        scene = FAMILIES[family](**params, name=name)
    except (ParkmindError, ValueError) as exc:
        return {"name": name, "family": family, "params": params, "kept": False, "reason": f"not buildable: {exc}"}
    result = certify_scene(scene, ladder=certify_ladder(budget)[:tiers])
    out = {"name": name, "family": family, "params": params, "geometry_hash": geometry_hash(scene),
           "time_s": round(time.perf_counter() - t0, 2)}
    if not result.success:
        tried = ", ".join(f"{a['tier']} {a['status']}" for a in result.attempts)
        return {**out, "kept": False, "reason": f"not certified ({tried})"}
    last = result.attempts[-1]
    return {**out, "kept": True, "certified_by": result.tier, "gear_changes": last.get("gear_changes")}


def generate_training(count_per_family: int = DEFAULT_COUNT, seed: int = DEFAULT_SEED, *, workers: int = 1,
                      tiers: int = CERTIFY_TIERS, budget: float = CERTIFY_BUDGET,
                      progress: Callable[[dict], None] | None = None) -> dict:
    """The training manifest (see the module docstring); ``workers`` processes certify in parallel."""
    samples = sample_training(count_per_family, seed)
    results: dict[str, dict] = {}
    if workers <= 1:
        for s in samples:
            results[s[0]] = _certify(s, tiers, budget)
            if progress is not None:
                progress(results[s[0]])
    else:
        with ProcessPoolExecutor(workers) as pool:
            futures = {pool.submit(_certify, s, tiers, budget): s[0] for s in samples}
            for future, name in futures.items():
                results[name] = future.result()
                if progress is not None:
                    progress(results[name])
    ordered = [results[s[0]] for s in samples]
    return {
        "format": TRAINING_FORMAT, "seed": seed, "count_per_family": count_per_family,
        "certification": {"tiers": tiers, "budget_s": budget},
        "instances": [{k: v for k, v in r.items() if k not in ("kept", "reason")} for r in ordered if r["kept"]],
        "dropped": [{"name": r["name"], "family": r["family"], "params": r["params"], "reason": r["reason"]}
                    for r in ordered if not r["kept"]],
    }
