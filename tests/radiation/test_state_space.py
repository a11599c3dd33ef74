"""State-space realisation of the radiation kernels (flotilla.radiation.state_space).

Databases: the Capytaine cuboid (one body, 6 x 6) and the WAMIT RM3 two-body case (12 x 12,
with coupling), kernels built as the model compiler builds them (dt = 0.05 s, cut-off where
every significant entry stays below 1 % of its peak). The references of every check are
computed here independently of the fitting code (retardation.py's Ogilvie relations,
ConvolutionMemory, scipy's solve_ivp).
"""

import logging
import pathlib

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from flotilla.radiation.convolution import ConvolutionMemory
from flotilla.radiation.retardation import (added_mass_from_kernel, cutoff_time, damping_from_kernel,
                                            retardation_functions)
from flotilla.radiation.state_space import (fit_radiation, frequency_response, impulse_response,
                                            passivity_violation)

ROOT = pathlib.Path(__file__).resolve().parents[2]
CUBOID = ROOT / "src" / "flotilla" / "examples" / "data" / "cuboid_single.nc"
from support.paths import find_shared, shared_data  # noqa: E402

RM3 = find_shared("wamit-rm3", "rm3")
SEMI = find_shared("wamit-iea15-semi", "IEA-15-240-RWT-UMaineSemi")
DT = 0.05
TOLERANCE = 0.01


def _kernel(db, cutoff=None):
    """Kernel as flotilla.model.compile._radiation_kernel builds it."""
    probe = np.arange(0.0, 200.0 + DT / 2, DT)
    K = retardation_functions(db.omega, db.radiation_damping, probe)
    tc = cutoff_time(probe, K, 0.01) if cutoff is None else cutoff
    n_lag = int(round(tc / DT)) + 1
    if n_lag > len(probe):
        probe = np.arange(n_lag) * DT
        K = retardation_functions(db.omega, db.radiation_damping, probe)
    return probe[:n_lag], K[:n_lag]


@pytest.fixture(scope="module", autouse=True)
def no_fit_cache():
    """The fits here are compared with their inputs: no disk cache (see test_fit_cache)."""
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("FLOTILLA_CACHE", "")
        yield


class Case:
    def __init__(self, db, **options):
        self.db = db
        self.t, self.K = _kernel(db)
        self.ss = fit_radiation(self.t, self.K, db.omega, db.added_mass, db.radiation_damping,
                                db.added_mass_infinite, tolerance=TOLERANCE, **options)
        # the realised kernel is the symmetric part (reciprocity), see the module docstring
        self.K_sym = 0.5 * (self.K + np.swapaxes(self.K, 1, 2))
        self.realised = self.ss.orders > 0


@pytest.fixture(scope="module")
def cuboid():
    from flotilla.hydro import load_database
    return Case(load_database(str(CUBOID)))


@pytest.fixture(scope="module")
def rm3():
    shared_data("wamit-rm3", "rm3.1")
    from flotilla.hydro import read_wamit
    return Case(read_wamit(str(RM3), water_density=1025))


@pytest.fixture(params=["cuboid", "rm3"])
def case(request):
    return request.getfixturevalue(request.param)


# -- structure and bookkeeping -------------------------------------------------------------

def test_bookkeeping_is_consistent(case):
    ss = case.ss
    n = case.K.shape[1]
    assert ss.A.shape == (ss.n_states, ss.n_states) and ss.B.shape == (ss.n_states, n)
    assert ss.C.shape == (n, ss.n_states)
    assert ss.n_states == ss.orders.sum() and ss.n_states > 0
    # every entry is exactly one of: realised, fallback, dropped
    status = case.realised.astype(int) + ss.fallback + ss.dropped
    np.testing.assert_array_equal(status, 1)
    assert set(ss.fallback_entries) == set(zip(*np.nonzero(ss.fallback)))
    # the realisation is symmetric (reciprocity) and a coupling needs both diagonal entries
    np.testing.assert_array_equal(ss.orders, ss.orders.T)
    for k, j in zip(*np.nonzero(case.realised)):
        assert case.realised[k, k] and case.realised[j, j]


def test_fast_form_matches_the_matrices(case):
    ss = case.ss
    rng = np.random.default_rng(0)
    z = rng.standard_normal(ss.n_states)
    nu = rng.standard_normal(ss.n)
    from flotilla.radiation.state_space import derivative, output
    np.testing.assert_allclose(derivative(ss, z, nu), ss.A @ z + ss.B @ nu, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(output(ss, z), ss.C @ z, rtol=1e-12,
                               atol=1e-12 * np.abs(ss.C).max())


def test_rm3_drops_the_yaw_noise_and_leaves_asymmetric_couplings_to_convolution(rm3):
    ss = rm3.ss
    # axisymmetric bodies: the yaw kernels are BEM noise (1e-11 of the other rotations)
    assert ss.dropped[5].all() and ss.dropped[11].all()
    # WAMIT's RM3 couplings violate reciprocity by up to 20 % of their peak: a passive
    # (reciprocal) realisation cannot carry them
    assert ss.fallback[0, 6] and ss.fallback[6, 0]
    assert np.nanmax(ss.asymmetry[ss.fallback]) > 0.05


def test_fit_reports_through_logging(cuboid, caplog):
    with caplog.at_level(logging.INFO, logger="flotilla.radiation.state_space"):
        fit_radiation(cuboid.t, cuboid.K, cuboid.db.omega, max_order=6)
    text = " ".join(r.getMessage() for r in caplog.records)
    assert "states" in text and "dropped" in text and "convolution" in text


# -- (a) time-domain accuracy --------------------------------------------------------------

def test_a_time_domain_kernel_within_tolerance(case):
    """Every realised entry within 1 % of its peak over [0, Tc] (the fitting target), against
    the kernel it realises (the symmetric part); against the original entry the asymmetry of
    the data adds at most ``asymmetry``."""
    K_fit = impulse_response(case.ss, case.t)
    for k, j in zip(*np.nonzero(case.realised)):
        ref = case.K_sym[:, k, j]
        error = np.abs(K_fit[:, k, j] - ref).max() / np.abs(ref).max()
        assert error <= TOLERANCE * (1 + 1e-9), (k, j, error)
        assert error == pytest.approx(case.ss.errors[k, j], rel=1e-6, abs=1e-9)
        original = np.abs(K_fit[:, k, j] - case.K[:, k, j]).max() / np.abs(case.K[:, k, j]).max()
        assert original <= TOLERANCE + case.ss.asymmetry[k, j] + 1e-9


# -- (b) frequency-domain accuracy -----------------------------------------------------------

def test_b_rebuilt_damping_and_added_mass(case):
    """B(w) and A(w) of the fit within 2 % of their peaks over the database band.

    Reference: B and A rebuilt from the kernel by Ogilvie's relations (what the convolution
    reproduces). The fit's target is 1 %; 2 % leaves room for the grid (the fit sees the same
    frequencies, so in practice the error is <= 1 %). For B, the part of the reference that is
    itself not passive (``reference_passivity_gap``, e.g. irregular-frequency spikes) is
    allowed on top, since a passive fit cannot follow it.
    """
    w = case.db.omega
    F = frequency_response(case.ss, w)
    B_fit, A_fit = F.real, -F.imag / w[:, None, None]        # K_hat = B - i w (A - A_inf)
    for k, j in zip(*np.nonzero(case.realised)):
        entry = case.K_sym[:, k:k + 1, j:j + 1]
        B_ref = damping_from_kernel(case.t, entry, w)[:, 0, 0]
        A_ref = added_mass_from_kernel(case.t, entry, w, np.zeros((1, 1)))[:, 0, 0]
        pB, pA = np.abs(B_ref).max(), np.abs(A_ref).max()
        gap = case.ss.reference_passivity_gap[k, j]
        assert np.abs(B_fit[:, k, j] - B_ref).max() <= (0.02 + gap) * pB, (k, j)
        assert np.abs(A_fit[:, k, j] - A_ref).max() <= 0.02 * pA, (k, j)


def test_b_against_the_database_where_the_kernel_agrees_with_it(case):
    """Against the database itself: at the frequencies where the kernel's own rebuild agrees
    with the database within 1 % (elsewhere the kernel's truncation at w_max and at Tc, not the
    fit, makes the difference), the fit is within 2 % of the database peak."""
    db = case.db
    w = db.omega
    B_db = 0.5 * (db.radiation_damping + np.swapaxes(db.radiation_damping, 1, 2))
    B_fit = frequency_response(case.ss, w).real
    checked = 0
    for k, j in zip(*np.nonzero(case.realised)):
        B_ker = damping_from_kernel(case.t, case.K_sym[:, k:k + 1, j:j + 1], w)[:, 0, 0]
        pB = np.abs(B_db[:, k, j]).max()
        agree = np.abs(B_ker - B_db[:, k, j]) <= 0.01 * pB
        checked += agree.sum()
        assert np.all(np.abs(B_fit[agree, k, j] - B_db[agree, k, j]) <= 0.02 * pB), (k, j)
    assert checked > 0


# -- (c) stability ---------------------------------------------------------------------------

def test_c_stable(case):
    eig = np.linalg.eigvals(case.ss.A)
    assert eig.real.max() < 0
    # the modal form: the eigenvalues are the stored poles (and their conjugates)
    poles = case.ss.state_pole
    expected = np.where(case.ss.state_kind == 2, np.conj(poles), poles)
    distance = np.abs(eig[:, None] - expected[None, :]).min(axis=1)
    assert distance.max() <= 1e-8 * np.abs(expected).max()


# -- (d) passivity ---------------------------------------------------------------------------

def test_d_passive_on_a_fine_grid(case):
    """Hermitian part of K_hat PSD on 2000 frequencies up to 5 w_max: violation >= -1e-9
    (relative to the largest eigenvalue, DOFs scaled by their diagonal kernel peaks)."""
    w = np.linspace(0.0, 5.0 * case.db.omega.max(), 2000)
    assert passivity_violation(case.ss, w) >= -1e-9
    # independently: unscaled Hermitian part, smallest eigenvalue against the largest entry scale
    F = frequency_response(case.ss, w)
    H = 0.5 * (F + np.conj(np.swapaxes(F, 1, 2)))
    s = np.where(case.ss.scale > 0, 1 / np.sqrt(np.where(case.ss.scale > 0, case.ss.scale, 1)), 0)
    ev = np.linalg.eigvalsh(H * s[None, :, None] * s[None, None, :])
    assert ev.min() >= -1e-9 * ev.max()


def test_d_the_cuboid_data_are_not_passive_and_enforcement_fixes_it(cuboid):
    """Without the enforcement the cuboid fit is not passive: the database stops at 2.5 rad/s
    with B still 35 % of its peak, and the fit of that cliff undershoots just above it (-2.6 %
    of the largest eigenvalue near 2.58 rad/s); with the enforcement it is passive (and still
    within the 1 % target, checked by the tests above)."""
    raw = fit_radiation(cuboid.t, cuboid.K, cuboid.db.omega, enforce_passivity=False)
    w = np.linspace(0.0, 5.0 * cuboid.db.omega.max(), 2000)
    assert passivity_violation(raw, w) < -1e-3
    assert cuboid.ss.passivity_enforced
    assert passivity_violation(cuboid.ss, w) >= -1e-9


# -- (e) time-domain simulation against the convolution --------------------------------------

def _simulate_against_convolution(case, j, w, t_end=300.0):
    ss = case.ss
    n = ss.n
    sol = solve_ivp(lambda t, z: ss.A @ z + ss.B[:, j] * np.cos(w * t), (0.0, t_end),
                    np.zeros(ss.n_states), method="RK45", rtol=1e-9, atol=1e-12,
                    t_eval=np.linspace(t_end - 4 * np.pi / w, t_end, 41))
    mu_ss = (ss.C @ sol.y).T                                       # (n_t, n)
    # reference: the convolution of the realised (symmetric) kernel entries
    kernel = np.where(case.realised[None], case.K_sym, 0.0)
    memory = ConvolutionMemory(kernel, DT, max_step=DT)
    e = np.zeros(n)
    e[j] = 1.0
    memory.start(e)
    n_steps = int(round(t_end / DT))
    grid = np.arange(n_steps + 1) * DT
    for m in range(n_steps):
        t0, t1 = grid[m], grid[m + 1]
        memory.append_step(t0, e * np.cos(w * t0), -e * w * np.sin(w * t0),
                           t1, e * np.cos(w * t1), -e * w * np.sin(w * t1))
    mu_conv = np.array([memory.integral(te, e * np.cos(w * te)) for te in sol.t])
    return mu_ss, mu_conv


@pytest.mark.parametrize("name, j, w", [("cuboid", 0, 0.9), ("cuboid", 5, 1.3),
                                        ("rm3", 2, 1.0), ("rm3", 8, 2.0)])
def test_e_harmonic_steady_state_matches_convolution(name, j, w, request):
    """nu_j = cos(w t) from rest, 300 s: the state-space memory force equals the convolution
    reference at steady state within 1.5 % of its amplitude, for every realised output.

    Budget: the fit is within 1 % of the kernel's B and A (its transform) at the database
    frequencies; the convolution's own discretisation error is ~(w dt)^2 / 12 < 0.1 %.
    """
    case = request.getfixturevalue(name)
    if not case.realised[j, j]:
        pytest.skip(f"entry ({j}, {j}) left to convolution")
    mu_ss, mu_conv = _simulate_against_convolution(case, j, w)
    for k in np.nonzero(case.realised[:, j])[0]:
        amplitude = np.abs(mu_conv[:, k]).max()
        assert np.abs(mu_ss[:, k] - mu_conv[:, k]).max() <= 0.015 * amplitude, (k, j)


# -- synthetic kernel with a known realisation -----------------------------------------------

def test_exact_low_order_kernel_is_recovered():
    """K(t) = exp(-0.3 t) (cos 1.2 t + 0.2 sin 1.2 t) is a 2-state system with
    K_hat(w) = (s + 0.54) / ((s + 0.3)^2 + 1.44) at s = -i w: recovered with 2 states."""
    t = np.arange(0.0, 40.0 + DT / 2, DT)
    k = np.exp(-0.3 * t) * (np.cos(1.2 * t) + 0.2 * np.sin(1.2 * t))
    K = k[:, None, None] * np.array([[2.0]])
    w = np.linspace(0.05, 4.0, 80)
    ss = fit_radiation(t, K, w)
    assert ss.orders[0, 0] == 2 and not ss.fallback.any()
    assert ss.errors[0, 0] < 1e-3
    s = -1j * w
    exact = 2.0 * (s + 0.54) / ((s + 0.3) ** 2 + 1.44)
    # the kernel stops at Tc = 40 s where it is exp(-12) ~ 6e-6 of its peak
    np.testing.assert_allclose(frequency_response(ss, w)[:, 0, 0], exact, atol=1e-3 * np.abs(exact).max())


# -- (f) comparison with an externally fitted model (OpenFAST SS_Fitting) ---------------------

def _read_ss_fitting(path):
    """OpenFAST/SS_Fitting ``.ss``: header, enabled DOFs, n_states, states per DOF, then A
    (n x n), B (n x 6), C (6 x n). Its output is the radiation force ``-mu`` (sign checked
    against the database damping: its Re K_hat is negative without the minus)."""
    lines = pathlib.Path(path).read_text().splitlines()
    n = int(lines[2].split()[0])
    rows = [np.array(line.split(), dtype=float) for line in lines[4:4 + 2 * n + 6]]
    A = np.array([r[:n] for r in rows[:n]])
    B = np.array([r[:6] for r in rows[n:2 * n]])
    C = np.array([r[:n] for r in rows[2 * n:2 * n + 6]])
    return A, B, -C


def test_f_iea_semi_agrees_with_the_external_fit():
    """Heave and pitch of the IEA-15 MW semi-submersible against the SS_Fitting model shipped
    with it (60 states, FDI method).

    Tolerance 10 % of the peak, not 5 %: the external fit itself deviates from the WAMIT
    damping by 8 % of the peak (order 6 for heave, 5 for pitch, peaks smoothed) while ours
    deviates by <= 5 % (heave; the kernel's cut-off at Tc ~ 47 s is most of it) and 2 % (pitch);
    the two agree within 8-9 %. We also check that ours is the closer one to the database.
    """
    shared_data("wamit-iea15-semi", "IEA-15-240-RWT-UMaineSemi.ss")
    from flotilla.hydro import read_wamit
    with pytest.warns(UserWarning):                  # no .out file: reference point at origin
        db = read_wamit(str(SEMI), water_density=1025, water_depth=200)
    t, K = _kernel(db)
    ss = fit_radiation(t, K, db.omega)
    A, B, C = _read_ss_fitting(SEMI.parent / (SEMI.name + ".ss"))
    assert np.linalg.eigvals(A).real.max() < 0
    w = db.omega
    I = np.eye(len(A))
    theirs = np.array([C @ np.linalg.solve(-1j * wi * I - A, B) for wi in w])
    ours = frequency_response(ss, w)
    for k in (2, 4):                                  # heave, pitch
        assert ss.orders[k, k] > 0
        peak = np.abs(ours[:, k, k]).max()
        assert np.abs(ours[:, k, k] - theirs[:, k, k]).max() <= 0.10 * peak
        B_db = db.radiation_damping[:, k, k]
        assert (np.abs(ours[:, k, k].real - B_db).max()
                <= np.abs(theirs[:, k, k].real - B_db).max())


# -- vector fitting (poles of the higher orders) ---------------------------------------------

def test_vector_fitting_recovers_known_poles():
    """Relaxed vector fitting of an exact rational K_hat with three pairs and one real pole,
    from data on s = -i w only, starting from generic poles: the poles are recovered."""
    from flotilla.radiation.state_space.poles import vector_fit_poles
    poles = np.array([-0.02 + 0.9j, -0.1 + 0.5j, -0.3 + 1.7j])
    residues = np.array([0.3 - 0.1j, 1.0 + 0.2j, -0.4 + 0.3j])
    w = np.linspace(0.01, 6.0, 800)
    s = -1j * w
    h = sum(r / (s - p) + np.conj(r) / (s - np.conj(p)) for r, p in zip(residues, poles))
    h = h + 0.5 / (s + 0.2)
    pr, pc = vector_fit_poles(s, h, n_pairs=3, n_real=1, bandwidth=2.0, min_decay=1e-4)
    found = np.sort_complex(pc)
    np.testing.assert_allclose(found, np.sort_complex(poles), rtol=1e-6)
    np.testing.assert_allclose(pr, [-0.2], rtol=1e-6)


def test_vector_fitting_takes_over_where_era_orders_are_too_low():
    """A kernel of four lightly damped modes (8 states) with ERA limited to 4 states: the
    vector-fitting orders meet the target; without them the entry is a fallback."""
    t = np.arange(0.0, 150.0 + DT / 2, DT)
    k = sum(a * np.exp(-d * t) * np.cos(w * t) for a, d, w in
            [(1.0, 0.08, 0.6), (0.6, 0.05, 0.9), (0.5, 0.2, 1.4), (0.3, 0.1, 2.1)])
    K = k[:, None, None] * np.array([[1.0]])
    w = np.linspace(0.05, 3.0, 60)
    ss = fit_radiation(t, K, w, max_order=4, vector_fit_order=24)
    assert not ss.fallback.any() and 4 < ss.orders[0, 0] <= 24
    assert max(ss.errors[0, 0], ss.damping_errors[0, 0], ss.added_mass_errors[0, 0]) <= TOLERANCE
    era_only = fit_radiation(t, K, w, max_order=4, vector_fit_order=0)
    assert era_only.fallback[0, 0]


def test_fit_cache(tmp_path, monkeypatch):
    """A fit is stored under $FLOTILLA_CACHE/state_space and read back (same realisation), and any
    change of an option is another entry."""
    t = np.arange(0.0, 40.0 + DT / 2, DT)
    K = (np.exp(-0.3 * t) * np.cos(1.2 * t))[:, None, None] * np.array([[2.0]])
    w = np.linspace(0.05, 4.0, 80)
    monkeypatch.setenv("FLOTILLA_CACHE", str(tmp_path))
    first = fit_radiation(t, K, w)
    files = list((tmp_path / "state_space").glob("*.pkl"))
    assert len(files) == 1
    again = fit_radiation(t, K, w)
    np.testing.assert_array_equal(again.state_c, first.state_c)
    np.testing.assert_array_equal(again.state_diagonal, first.state_diagonal)
    fit_radiation(t, K, w, tolerance=0.02)
    assert len(list((tmp_path / "state_space").glob("*.pkl"))) == 2


def test_fit_cache_key_covers_every_module_of_the_fit():
    """The cache key holds the source of every module of the state-space package (found on
    disk, so a new module is covered) and of the retardation functions."""
    import pkgutil

    import flotilla.radiation.state_space as package
    from flotilla.radiation.state_space import cache

    modules = set(cache.fit_modules())
    own = {f"{package.__name__}.{info.name}" for info in pkgutil.iter_modules(package.__path__)}
    assert own and own <= modules
    assert {package.__name__, "flotilla.radiation.retardation"} <= modules


@pytest.mark.parametrize("changed", ["flotilla.radiation.retardation",
                                     "flotilla.radiation.state_space.passivity"])
def test_a_change_of_a_fit_module_refits(tmp_path, monkeypatch, changed):
    """A change in the source of one module the fit depends on gives another cache key, so the
    next fit does not read the stored one but fits again."""
    from flotilla.radiation.state_space import cache, matrix_fit

    t = np.arange(0.0, 40.0 + DT / 2, DT)
    K = (np.exp(-0.3 * t) * np.cos(1.2 * t))[:, None, None] * np.array([[2.0]])
    w = np.linspace(0.05, 4.0, 80)
    monkeypatch.setenv("FLOTILLA_CACHE", str(tmp_path))
    calls = []
    original = matrix_fit.fit_matrix
    monkeypatch.setattr(matrix_fit, "fit_matrix", lambda *a: calls.append(1) or original(*a))
    cache.source_digest.cache_clear()
    fit_radiation(t, K, w)
    fit_radiation(t, K, w)
    assert len(calls) == 1                                     # the second one is read back
    source = cache.module_source
    monkeypatch.setattr(cache, "module_source",
                        lambda name: source(name) + (b"\n# changed\n" if name == changed else b""))
    cache.source_digest.cache_clear()
    try:
        fit_radiation(t, K, w)
    finally:
        monkeypatch.undo()
        cache.source_digest.cache_clear()
    assert len(calls) == 2
    assert len(list((tmp_path / "state_space").glob("*.pkl"))) == 2


def test_fit_runs_with_one_blas_thread():
    """Inside the fit's context every BLAS library runs one thread, and the previous numbers
    are restored after it."""
    threadpoolctl = pytest.importorskip("threadpoolctl")
    from flotilla.radiation.state_space.fit import single_threaded_blas

    before = [info["num_threads"] for info in threadpoolctl.threadpool_info()]
    with single_threaded_blas():
        inside = [info for info in threadpoolctl.threadpool_info() if info["user_api"] == "blas"]
        assert inside and all(info["num_threads"] == 1 for info in inside)
    assert [info["num_threads"] for info in threadpoolctl.threadpool_info()] == before


def test_bodies_without_interaction_are_fitted_block_by_block(cuboid, monkeypatch):
    """Three identical bodies without interaction (block-diagonal kernels): one 6-DOF fit,
    reused for every body; the realisation is block-diagonal and each block's frequency
    response is the single body's, exactly; nothing realised or convolved between bodies."""
    from flotilla.radiation.state_space import matrix_fit as module
    calls = []
    original = module.fit_matrix
    monkeypatch.setattr(module, "fit_matrix", lambda *a: calls.append(1) or original(*a))
    n_body = 3
    K = np.zeros((len(cuboid.t), 6 * n_body, 6 * n_body))
    big = lambda a: np.kron(np.eye(n_body), np.ones((6, 6)))[None] * np.tile(a, (1, n_body, n_body))  # noqa: E731
    K[:] = big(cuboid.K)
    db = cuboid.db
    ss = fit_radiation(cuboid.t, K, db.omega, big(db.added_mass), big(db.radiation_damping),
                       big(db.added_mass_infinite[None])[0], tolerance=TOLERANCE)
    assert len(calls) == 1
    assert ss.n_states == n_body * cuboid.ss.n_states
    omega = np.linspace(0.05, 3.0, 60)
    single = frequency_response(cuboid.ss, omega)
    response = frequency_response(ss, omega)
    for b in range(n_body):
        block = slice(6 * b, 6 * b + 6)
        np.testing.assert_allclose(response[:, block, block], single, rtol=1e-12, atol=1e-12 * np.abs(single).max())
        np.testing.assert_array_equal(ss.orders[block, block], cuboid.ss.orders)
        np.testing.assert_array_equal(ss.fallback[block, block], cuboid.ss.fallback)
    between = np.kron(np.eye(n_body), np.ones((6, 6))) == 0
    assert not response[:, between].any() and not ss.orders[between].any() and not ss.fallback[between].any()
    assert ss.dropped[between].all() and ss.passivity == cuboid.ss.passivity
    from flotilla.radiation.state_space import derivative, output
    rng = np.random.default_rng(2)
    z, nu = rng.standard_normal(ss.n_states), rng.standard_normal(ss.n)
    np.testing.assert_allclose(derivative(ss, z, nu), ss.A @ z + ss.B @ nu, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(output(ss, z), ss.C @ z, rtol=1e-12, atol=1e-12)
