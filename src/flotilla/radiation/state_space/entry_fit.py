"""The order search of one kernel entry: ERA's poles, their refinement, then vector fitting's."""

from __future__ import annotations

import numpy as np

from .poles import VECTOR_FIT_PAIRS, VECTOR_FIT_REAL, era_poles, vector_fit_poles
from .target import EntryTarget


def fit_entry(target: EntryTarget, refs, svd, dt_s, tolerance, max_order, goal, vf=None,
                vf_order=0):
    """Lowest order whose errors are within ``goal`` (< tolerance, headroom for the passivity
    enforcement); else the best fit if it is within ``tolerance``. Returns (fit, ok).

    Orders 2 to ``max_order`` take ERA's poles; then, with ``vf = (s, K_hat(s))``, orders up to
    ``vf_order`` take vector fitting's."""
    tried = []

    def finish(rec, limit):
        rec["errors"] = target.errors(rec["pr"], rec["pc"], rec["c"], refs, full=True)
        return rec["errors"].max() <= limit

    for order in range(2, max_order + 1):
        pr, pc = era_poles(svd, order, dt_s, target.min_decay)
        if len(pr) + 2 * len(pc) == 0:
            continue
        c = target.solve(pr, pc)
        rec = dict(pr=pr, pc=pc, c=c, score=target.errors(pr, pc, c, refs).max())
        tried.append(rec)
        if rec["score"] <= goal and finish(rec, goal):
            return rec, True
    if not tried:
        raise ValueError("no pole found for a radiation kernel entry")
    # refinement (variable projection + IRLS) of the most promising ERA orders: the lowest ones
    # within 4x the goal, then the best one and the largest one
    near = [r for r in tried if r["score"] <= 4 * goal][:3]
    candidates = near + sorted(tried, key=lambda r: r["score"])[:1] + tried[-1:]
    seen = set()
    for rec in candidates:
        n_states = len(rec["pr"]) + 2 * len(rec["pc"])
        if n_states in seen:
            continue
        seen.add(n_states)
        pr, pc = target.varpro(rec["pr"], rec["pc"])
        c = target.irls(pr, pc, target.solve(pr, pc), refs)
        refined = dict(pr=pr, pc=pc, c=c, score=target.errors(pr, pc, c, refs).max())
        tried.append(refined)
        if refined["score"] <= goal and finish(refined, goal):
            return refined, True
    # last, higher orders with the poles of vector fitting of K_hat(w) (frequency domain), which
    # follow the sharp, delayed resonances of coupling kernels where ERA's poles of K(t) do not
    # (only for entries ERA's best fit leaves outside the tolerance: where ERA's poles suffice
    # their fits are the easier ones to keep passive)
    best = min(tried, key=lambda r: r["score"])
    if finish(best, tolerance):
        return best, True
    if vf is not None and vf_order > max_order:
        s, h = vf
        best_score, stalled = np.inf, 0                   # among vector fitting's orders
        for n_pairs in VECTOR_FIT_PAIRS:
            # stop at the order limit, or when two orders in a row gained less than 10 %
            if 2 * n_pairs + VECTOR_FIT_REAL > vf_order or stalled >= 2:
                break
            pr, pc = vector_fit_poles(s, h, n_pairs, VECTOR_FIT_REAL, target.bandwidth, target.min_decay)
            c = target.solve(pr, pc)
            rec = dict(pr=pr, pc=pc, c=c, score=target.errors(pr, pc, c, refs).max())
            if goal < rec["score"] <= 2.5 * goal:
                c = target.irls(pr, pc, c, refs, iterations=4)
                rec.update(c=c, score=target.errors(pr, pc, c, refs).max())
            tried.append(rec)
            if rec["score"] <= goal and finish(rec, goal):
                return rec, True
            stalled = stalled + 1 if rec["score"] > 0.9 * best_score else 0
            best_score = min(best_score, rec["score"])
    best = min(tried, key=lambda r: r["score"])
    return best, finish(best, tolerance)

