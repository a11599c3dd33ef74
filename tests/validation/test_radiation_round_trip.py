"""The radiation kernels of the shipped cuboid model (``tc1``) against independent references.

The model compiler grows the cut-off time until B(w) rebuilt from K(t) matches the database
within ``kernel_tolerance`` (1 %) of each significant entry's peak below 80 % of the highest
database frequency (``flotilla.radiation.retardation.round_trip_cutoff_time``), so B's round trip
on that band is met by construction whenever the search ends before its grid does; what is
checked here is what the cut-off was not chosen on:

- the search ended inside its grid (``MAX_CUTOFF_TIME``), i.e. the target was reached;
- K(t) against Ogilvie's integral ``(2 / pi) int_0^w_max B(w) cos(w t) dw`` of the same
  piecewise-linear B(w) evaluated by adaptive quadrature (QUADPACK's QAWO, scipy), at times up
  to the cut-off: within 1e-4 of the peak of K (the closed-form integration of each linear piece
  is exact, so what remains is the quadrature's own error);
- A(w) rebuilt from K(t) and A_inf against the BEM's A(w) within 2 % of the peak of A, over the
  band where B is significant (diagonal B above 5 % of its peak) and below 80 % of the highest
  database frequency (the truncation at w_max causes a Gibbs-type deviation in the last 20 % of
  the band, docs/theory.md). A_inf is fitted to A(w) as a constant (its mean over that band), so
  only the frequency dependence of A is tested, and that comes from K alone.
"""

import numpy as np
from scipy.integrate import quad

from flotilla.model.compile import MAX_CUTOFF_TIME
from flotilla.radiation.retardation import added_mass_from_kernel

from support.cases import build_model, cuboid_case


def _model():
    return build_model(cuboid_case())


def test_cut_off_search_reached_its_target():
    r = _model().radiation
    assert 0.0 < r.cutoff_time < MAX_CUTOFF_TIME


def test_kernels_match_ogilvies_integral_by_quadrature():
    model = _model()
    db, r = model.hydro_database, model.radiation
    w = np.concatenate([[0.0], db.omega])
    samples = np.linspace(0, len(r.time) - 1, 12).round().astype(int)
    for k in range(6):
        b = np.concatenate([[0.0], db.radiation_damping[:, k, k]])
        peak = np.abs(r.kernel[:, k, k]).max()
        for i in samples:
            t = float(r.time[i])
            if t == 0.0:
                value = quad(np.interp, 0.0, w[-1], args=(w, b), points=w[1:-1], limit=500)[0]
            else:
                value = sum(quad(np.interp, lo, hi, args=(w, b), weight="cos", wvar=t)[0]
                            for lo, hi in zip(w[:-1], w[1:]))
            assert abs(r.kernel[i, k, k] - 2.0 / np.pi * value) < 1e-4 * peak, (k, t)


def test_kernels_rebuild_the_added_mass():
    model = _model()
    db, r = model.hydro_database, model.radiation
    w = db.omega
    A_r = added_mass_from_kernel(r.time, r.kernel, w, r.added_mass_infinite)
    worst = []
    for k in range(6):
        B, A = db.radiation_damping[:, k, k], db.added_mass[:, k, k]
        band = (np.abs(B) > 0.05 * np.abs(B).max()) & (w <= 0.8 * w[-1])
        error_a = np.max(np.abs(A_r[band, k, k] - A[band])) / np.abs(A).max()
        worst.append((k, error_a))
        assert error_a < 0.02, (k, error_a)
    print("\n" + "; ".join(f"dof {k}: A {100 * a:.2f} %" for k, a in worst))
