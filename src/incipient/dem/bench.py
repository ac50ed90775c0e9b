"""Time per step of the DEM scenes (``incipient dem bench``, ``make bench``)."""

from __future__ import annotations

import time

from ..parameters import Parameters
from ..validation import check_int
from .scenes import bed_scene, pocket_scene

__all__ = ["bench_scene"]


def bench_scene(scene: str = "pocket", bodies: int | None = None, steps: int | None = None) -> dict:
    """Wall time per implicit step, measured on a scene after a warm-up (compilation excluded).

    pocket: the particle resting in its pocket under a held load of 0.3 (W - lift); bed: ``bodies``
    ellipses settling on a row of cylinders between walls.
    """
    if scene == "pocket":
        sc = pocket_scene(Parameters(f=0.75, alpha_deg=15.0), 1e-3)
        n_bodies = 1
        steps = check_int("steps", 20000 if steps is None else steps, 1)
        kw = dict(load_k=0.3)
    elif scene == "bed":
        n_bodies = check_int("bodies", 100 if bodies is None else bodies, 1)
        sc = bed_scene(n_bodies)
        steps = check_int("steps", max(20, 20000 // n_bodies) if steps is None else steps, 1)
        kw = {}
    else:
        raise ValueError(f"scene must be 'pocket' or 'bed', got {scene!r}")
    st = sc.state()
    sc.run(st, 20, **kw)  # warm-up: compile or load the cache, settle the first contacts
    t = time.perf_counter()
    out = sc.run(st, steps, **kw)
    seconds = time.perf_counter() - t
    return {"scene": scene, "bodies": n_bodies, "steps": out["steps"], "us_per_step": seconds / max(out["steps"], 1) * 1e6,
            "integrator": sc.integrator, "status": out["status"], "newton_iterations": int(sc.counters[2]),
            "failed_steps": int(sc.counters[3])}
