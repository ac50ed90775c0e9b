"""The claims of the paper's Section 4, each tested with numbers computed from the model.

Each ``claim_N`` returns a :class:`Claim` with a verdict computed from the numbers, never typed:
``holds`` is True, False, or None for "partly". The book's claims chapter renders these.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from .parameters import Parameters
from .pocket import MODES
from .reference_curves import reference_band
from .threshold import panel_curves

__all__ = ["Claim", "PAPER_F", "PAPER_ALPHA", "panel", "governing_tau", "analytic_claims"]

PAPER_F = (1.0, 0.75, 0.5)
PAPER_ALPHA = (0.0, 15.0, 35.0)
#: Where tau* is compared between panels: one friction Reynolds number in each regime.
RE_LAMINAR, RE_TURBULENT = 0.1, 1000.0


@dataclass
class Claim:
    number: int
    text: str
    holds: bool | None
    verdict: str
    header: tuple = ()
    rows: list = field(default_factory=list)


@lru_cache(maxsize=64)
def panel(f: float, alpha_deg: float, **kw):
    """Pocket and curves of one panel with the paper's defaults (cached)."""
    return panel_curves(Parameters(f=f, alpha_deg=alpha_deg, **kw))


def governing_tau(f, alpha_deg, re_star, mode=None):
    """tau* of the governing mode (or of ``mode``) at ``re_star``, by log-log interpolation; nan if none."""
    pk, curves = panel(f, alpha_deg)
    mode = mode or pk.governing
    if mode is None:
        return float("nan")
    regime = "laminar" if re_star < 4 else "turbulent"
    for c in curves:
        if c.mode == mode and c.regime == regime and len(c.re_star) > 1:
            if not c.re_star[0] <= re_star <= c.re_star[-1]:
                return float("nan")
            return float(np.exp(np.interp(np.log(re_star), np.log(c.re_star), np.log(c.tau_star))))
    return float("nan")


def _verdict(flags):
    flags = list(flags)
    if all(flags):
        return True, "holds"
    if not any(flags):
        return False, "does not hold"
    return None, f"holds in {sum(flags)} of {len(flags)} cases"


def claim_1():
    rows, flags = [], []
    for f in PAPER_F:
        for al in PAPER_ALPHA:
            pk, curves = panel(f, al)
            if pk.governing is None:
                rows.append((f, al, "not at rest", "–", "–"))
                continue
            lam = [c for c in curves if c.mode == pk.governing and c.regime == "laminar"][0]
            tur = [c for c in curves if c.mode == pk.governing and c.regime == "turbulent"][0]
            down = bool(np.all(np.diff(lam.tau_star) < 0))
            up = bool(np.all(np.diff(tur.tau_star) > 0))
            flags.append(down and up)
            rows.append((f, al, pk.governing,
                         f"{lam.tau_star[0]:.4f} → {lam.tau_star[-1]:.4f} ({'falls' if down else 'does not fall'})",
                         f"{tur.tau_star[0]:.4f} → {tur.tau_star[-1]:.4f} ({'rises' if up else 'does not rise'})"))
    holds, verdict = _verdict(flags)
    return Claim(1, "Two regions: tau* falls with Re* in the low-Re* region and rises in the high-Re* region.",
                 holds, verdict, ("f", "α", "governing", "laminar τ* (ends)", "turbulent τ* (ends)"), rows)


def claim_2():
    rows, flags = [], []
    for f in PAPER_F:
        for re in (RE_LAMINAR, RE_TURBULENT):
            taus = {al: governing_tau(f, al, re) for al in PAPER_ALPHA}
            finite = {al: t for al, t in taus.items() if np.isfinite(t)}
            best = max(finite, key=finite.get) if finite else None
            flags.append(best == 0.0)
            rows.append((f, f"{re:g}", *(f"{taus[al]:.4f}" if np.isfinite(taus[al]) else "–" for al in PAPER_ALPHA),
                         "α = 0°" if best == 0.0 else f"α = {best:g}°"))
    holds, verdict = _verdict(flags)
    return Claim(2, "For alpha = 0 the particle exposes the least area: the highest tau* of the three inclinations.",
                 holds, verdict, ("f", "Re*", "τ* at α = 0°", "τ* at 15°", "τ* at 35°", "highest"), rows)


def claim_3():
    rows, flags = [], []
    for al in PAPER_ALPHA:
        pk, _ = panel(1.0, al)
        flags.append(pk.governing == "rolling")
        rows.append((al, pk.governing, *(f"{pk.K[m]:.4f}" for m in MODES)))
    holds, verdict = _verdict(flags)
    return Claim(3, "For f = 1 (sphere) the governing mode is rolling.", holds, verdict,
                 ("α", "governing", "K_r", "K_s", "K_sc"), rows)


def claim_4():
    rows, flags = [], []
    for al in PAPER_ALPHA:
        gov = [panel(f, al)[0].governing for f in PAPER_F]
        rest = [g for g in gov if g is not None]
        flags.append(rest[0] == "rolling" and rest[-1] == "sliding")
        rows.append((al, *(g or "not at rest" for g in gov)))
    holds, verdict = _verdict(flags)
    return Claim(4, "As f decreases, the governing mode changes from rolling to sliding.", holds, verdict,
                 ("α", "f = 1", "f = 0.75", "f = 0.5"), rows)


def claim_5(tolerance=0.10):
    rows, flags = [], []
    for al in PAPER_ALPHA:
        taus = [governing_tau(0.75, al, RE_TURBULENT, mode=m) for m in MODES]
        ks = [panel(0.75, al)[0].K[m] for m in MODES]
        spread = max(taus) / min(taus) - 1.0
        flags.append(spread < tolerance)
        rows.append((al, *(f"{t:.4f}" for t in taus), f"{spread:.1%}", ", ".join(f"{k:.3f}" for k in ks)))
    holds, verdict = _verdict(flags)
    return Claim(5, f"For f = 0.75 the three modes nearly coincide (here: tau* within {tolerance:.0%} at Re* = "
                 f"{RE_TURBULENT:g}).", holds, verdict,
                 ("α", "τ* rolling", "τ* sliding", "τ* special", "spread", "K_r, K_s, K_sc"), rows)


def claim_6():
    rows, flags = [], []
    for al in PAPER_ALPHA:
        k75, k50 = panel(0.75, al)[0].K, panel(0.5, al)[0].K
        r_up = k50["rolling"] > k75["rolling"]
        s_down = k50["sliding"] < k75["sliding"]
        flags.append(r_up and s_down)
        rows.append((al, f"{k75['rolling']:.3f} → {k50['rolling']:.3f}", f"{k75['sliding']:.3f} → {k50['sliding']:.3f}",
                     "yes" if r_up else "no", "yes" if s_down else "no"))
    holds, verdict = _verdict(flags)
    return Claim(6, "For f < 0.75 rolling needs more stress and sliding less.", holds, verdict,
                 ("α", "K_r, f 0.75 → 0.5", "K_s, f 0.75 → 0.5", "rolling up", "sliding down"), rows)


def claim_7():
    rows, flags = [], []
    for al in PAPER_ALPHA:
        taus = {f: governing_tau(f, al, RE_LAMINAR) for f in PAPER_F}
        others = [taus[f] for f in (1.0, 0.75) if np.isfinite(taus[f])]
        if not np.isfinite(taus[0.5]):
            rows.append((al, *(f"{taus[f]:.4f}" if np.isfinite(taus[f]) else "–" for f in PAPER_F), "f = 0.5 not at rest"))
            continue
        low = all(taus[0.5] < t for t in others)
        flags.append(low)
        rows.append((al, *(f"{taus[f]:.4f}" for f in PAPER_F), "yes" if low else "no"))
    holds, verdict = _verdict(flags)
    return Claim(7, f"In the laminar range tau* is lower for f = 0.5 (here at Re* = {RE_LAMINAR:g}).", holds, verdict,
                 ("α", "τ* f = 1", "τ* f = 0.75", "τ* f = 0.5", "lowest for f = 0.5"), rows)


def claim_9():
    rows, flags = [], []
    for f in PAPER_F:
        for al in PAPER_ALPHA:
            pk, curves = panel(f, al)
            if pk.governing is None:
                rows.append((f, al, "not at rest", "–"))
                if f < 0.75 and al == 35.0:
                    flags.append(False)
                continue
            re = np.concatenate([c.re_star for c in curves if c.mode == pk.governing])
            tau = np.concatenate([c.tau_star for c in curves if c.mode == pk.governing])
            lo, hi = reference_band(re)
            inside = (tau >= lo) & (tau <= hi)
            share = float(np.mean(inside))
            if f >= 0.75 or al == 35.0:  # the cases the paper names
                flags.append(share > 0.5)
            below = float(np.mean(tau < lo))
            rows.append((f, al, f"{share:.0%}", f"{below:.0%}"))
    holds, verdict = _verdict(flags)
    return Claim(9, "Results fall within the experimental limits for f = 1 and 0.75 at all inclinations, and for "
                 "f = 0.5 at alpha = 35 deg (here: most of the governing curve inside the band of published fits).",
                 holds, verdict, ("f", "α", "governing curve inside the band", "below the band"), rows)


def analytic_claims():
    """Claims 1-7 and 9 (claim 8 needs the DEM)."""
    return [claim_1(), claim_2(), claim_3(), claim_4(), claim_5(), claim_6(), claim_7(), claim_9()]
