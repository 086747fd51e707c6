"""Normal forms on constructed descriptor systems (Eq. 41-46, 81-82).

References: systems built from a chosen normal form by a random linear map, a
random near-identity polynomial map and a non-identity E with extra stable
states (docs/references.md Sec. 5, tests/analyses/_normal_form_models.py), and
Kuznetsov's n-dimensional formula for the cubic Hopf coefficient
(docs/references.md Sec. 5).

Coefficients found in the physical system live in the coordinates zeta of the
gauged eigenvectors; the construction's coordinates z are related by
zeta_j = s_j z_j, s_j = w_j^H E v_j^true, so a monomial coefficient maps as
N^z_{j,m} = N^zeta_{j,m} prod_i s_i^{m_i} / s_j (``to_construction``).

Tolerances: every system here is O(1)-conditioned (random maps I + 0.4 G),
so the recovered numbers carry ~1e-12 rounding; 1e-8 (1e-6 where the issue
asks for it) is a margin of >1e3 that no modelling error could hide in.
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from analyses.errors import AnalysisInputError
from analyses.normal_form import (DOUBLE_HOPF_TERMS, as_multilinear, double_hopf_normal_form,
                                  hopf_normal_form, polar_quotient)
from analyses.normal_form.polynomial import derivative_along

sys.path.insert(0, str(Path(__file__).parent))
import _normal_form_models as models  # noqa: E402

COEFFS = dict(c=0.3 + 0.2j, d=-0.5 + 0.1j, a_LL=-1.0 + 0.5j, a_LH=-0.3 + 0.2j,
              a_HL=-0.7 - 0.4j, a_HH=-1.2 + 0.3j)


def scales(system, manifold):
    """s_j = w_j^H E v_j^true for every center coordinate."""
    k = manifold.V.shape[1]
    return np.array([np.vdot(manifold.W[:, j], system.E @ (system.S @ system.Phi[:, j]))
                     for j in range(k)])


def to_construction(value, j, m, s):
    return value * np.prod(s ** np.array(m)) / s[j]


def invariants(c):
    """Combinations unchanged by z_L -> alpha z_L, z_H -> beta z_H and by the resonant
    near-identity maps z_L -> z_L + p conj(z_L) z_H, z_H -> z_H + q z_L^2 (docs/normal-form.md)."""
    return np.array([(2 * c["a_LL"] + c["a_HL"]) / (c["c"] * c["d"]),
                     c["a_HH"] / c["a_LH"].real,
                     abs(c["c"]) ** 2 / c["a_LH"].real])


# ---------------------------------------------------------------- single Hopf

@pytest.mark.parametrize("a", [0.0, 0.05])
def test_stuart_landau_coefficient_is_minus_one(a):
    """z' = (a + i) z - z|z|^2 through x = S(u + Q(u,u)) in 6-D with E != I."""
    system = models.stuart_landau_system(a, seed=3, n=6)
    nf = hopf_normal_form(system.E, system.L, system.F2, system.F3, 1j)
    s = scales(system, nf.manifold)
    l_true = to_construction(nf.coefficient, 0, (2, 1), s)
    # The quadratic map leaves no z|z|^2 component in K_true, so even at a != 0 the
    # homological gauge W^H E K_(2,1) = 0 coincides with the construction's: l = -1 exactly.
    assert abs(l_true - (-1.0)) < 1e-8
    assert abs(nf.eigenvalue - complex(a, 1.0)) < 1e-10


def test_hopf_gauge_shift_off_bifurcation():
    """With a cubic map C the construction's K_true has a z|z|^2 part kappa along v; at
    a != 0 the bordered gauge then gives l = l_true + (m.lam - lam) kappa (Eq. 82 with
    w^H E K_m = 0), m.lam - lam = 2a. At a = 0 the coefficient is gauge-free."""
    for a in (0.0, 0.05):
        system = models.stuart_landau_system(a, seed=5, n=6, c_scale=0.3)
        nf = hopf_normal_form(system.E, system.L, system.F2, system.F3, 1j)
        s = scales(system, nf.manifold)
        K_true = system.K_true_coeffs()
        kappa = np.vdot(nf.manifold.W[:, 0], system.E @ K_true[(2, 1)]) / (s[0] ** 2 * s[1])
        l_zeta_true = -1.0 / abs(s[0]) ** 2
        expected = l_zeta_true + 2 * a * kappa
        assert abs(nf.manifold.coefficient(0, (2, 1)) - expected) < 1e-8 * abs(expected)
        if a > 0:
            assert abs(2 * a * kappa) > 1e-3 * abs(expected)   # the shift is really there


def kuznetsov_c1(A, Bf, Cf, q=None):
    """c1 = g21 / 2 for x' = A x + B(x,x)/2 + C(x,x,x)/6 (Kuznetsov Sec. 3.5 / 8.7):
    g21 = <p,C(q,q,qb)> - 2<p,B(q,A^-1 B(q,qb))> + <p,B(qb,(2 i w - A)^-1 B(q,q))>,
    A q = i w q (|q| = 1 unless q is given), <p, q> = 1; Re c1 / omega = l1.
    Bf, Cf: bilinear / trilinear callables."""
    ev, R = np.linalg.eig(A)
    upper = np.flatnonzero(ev.imag > 0)
    i = upper[np.argmin(np.abs(ev.real[upper]))]    # the critical root on the imaginary axis
    omega = ev[i].imag
    q = R[:, i] / np.linalg.norm(R[:, i]) if q is None else q
    evT, RT = np.linalg.eig(A.T)
    p = RT[:, int(np.argmin(np.abs(evT + 1j * omega)))]
    p = p / np.conj(np.vdot(p, q))
    n = len(A)
    g21 = (np.vdot(p, Cf(q, q, q.conj()))
           - 2 * np.vdot(p, Bf(q, np.linalg.solve(A, Bf(q, q.conj()))))
           + np.vdot(p, Bf(q.conj(), np.linalg.solve(2j * omega * np.eye(n) - A, Bf(q, q)))))
    return g21 / 2, omega


def hopf_matrix(rng, n, omega=1.3):
    """Random real (n, n) matrix with eigenvalues +-i omega and the rest in Re < -0.3."""
    P = rng.standard_normal((n, n)) + 2 * np.eye(n)
    J = np.zeros((n, n))
    J[:2, :2] = [[0.0, -omega], [omega, 0.0]]
    J[2:, 2:] = models._stable_block(rng, n - 2)
    return P @ J @ np.linalg.inv(P)


def bilinear(T):
    return lambda x, y: np.einsum("ijk,j,k->i", T, x, y)


def trilinear(T):
    return lambda x, y, z: np.einsum("ijkl,j,k,l->i", T, x, y, z)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_hopf_matches_kuznetsov(seed):
    """Random 7-D descriptor systems at a Hopf point, F2, F3 as dense non-symmetric tensors."""
    rng = np.random.default_rng(seed)
    n = 7
    A = hopf_matrix(rng, n)
    B = models.random_symmetric(rng, n, 2, 1.0)
    C = models.random_symmetric(rng, n, 3, 1.0)
    E = np.eye(n) + 0.4 * rng.standard_normal((n, n))
    # E x' = L x + F2(x,x) + F3(x,x,x) with F2 = E B / 2, F3 = E C / 6; hand the
    # tensors over unsymmetrized (a random skew part added) to exercise symmetrization.
    T2 = np.einsum("ia,ajk->ijk", E, B) / 2
    T3 = np.einsum("ia,ajkl->ijkl", E, C) / 6
    skew = rng.standard_normal((n, n, n))
    T2 = T2 + (skew - np.transpose(skew, (0, 2, 1)))
    nf = hopf_normal_form(E, E @ A, T2, T3, 1.3j)
    c1, omega = kuznetsov_c1(A, bilinear(B), trilinear(C))
    assert abs(nf.coefficient - c1) < 1e-8 * abs(c1)
    assert abs(nf.first_lyapunov - c1.real / omega) < 1e-8 * abs(c1)


def test_hopf_on_singular_E_matches_reduced_ode():
    """Index-1 descriptor system (E = blkdiag(E_d, 0), 4 differential + 3 algebraic
    states, nonlinear algebraic rows): the pencil computation equals Kuznetsov's c1 of
    the ODE obtained by eliminating the algebraic states to cubic order, evaluated with
    q = the differential part of our v (so both use the same amplitude coordinate)."""
    rng = np.random.default_rng(21)
    nd, na = 4, 3
    n = nd + na
    A_t = hopf_matrix(rng, nd, omega=0.8)
    E_d = np.eye(nd) + 0.4 * rng.standard_normal((nd, nd))
    Bc, Cc = rng.standard_normal((nd, na)), rng.standard_normal((na, nd))
    D = -2 * np.eye(na) + 0.4 * rng.standard_normal((na, na))
    A = E_d @ A_t + Bc @ np.linalg.solve(D, Cc)    # so that the reduced matrix is A_t
    E = np.zeros((n, n))
    E[:nd, :nd] = E_d
    L = np.block([[A, Bc], [Cc, D]])
    T2 = models.random_symmetric(rng, n, 2, 0.5)
    T3 = models.random_symmetric(rng, n, 3, 0.5)
    F2, F3 = bilinear(T2), trilinear(T3)
    Dinv = np.linalg.inv(D)

    def state(x):
        """z(x) = Z1 x + Z2(x,x) + Z3(x,x,x) solving the algebraic rows to cubic order."""
        z1 = np.concatenate([x, -Dinv @ Cc @ x])
        z2 = np.concatenate([np.zeros(nd), -Dinv @ F2(z1, z1)[nd:]])
        z3 = np.concatenate([np.zeros(nd), -Dinv @ (2 * F2(z1, z2) + F3(z1, z1, z1))[nd:]])
        return z1, z2, z3

    def q2(x):   # quadratic form of the reduced right-hand side (times E_d)
        z1, z2, _ = state(x)
        return Bc @ z2[nd:] + F2(z1, z1)[:nd]

    def q3(x):
        z1, z2, z3 = state(x)
        return Bc @ z3[nd:] + (2 * F2(z1, z2) + F3(z1, z1, z1))[:nd]

    Ei = np.linalg.inv(E_d)
    Bf = lambda x, y: 2 * Ei @ (q2(x + y) - q2(x - y)) / 4                    # noqa: E731
    Cf = lambda x, y, z: 6 * Ei @ sum(s * t * q3(x + s * y + t * z)           # noqa: E731
                                      for s in (1, -1) for t in (1, -1)) / 24
    nf = hopf_normal_form(E, L, T2, T3, 0.8j)
    c1, _ = kuznetsov_c1(A_t, Bf, Cf, q=nf.manifold.V[:nd, 0])
    assert abs(nf.eigenvalue - 0.8j) < 1e-10
    assert abs(nf.coefficient - c1) < 1e-8 * abs(c1)


# ------------------------------------------------------------- 1:2 double Hopf

def predicted_one_two(system, manifold, coeffs_z, lam):
    """Coefficients our gauge must give for the construction, by reparameterization.

    K_ours = K_true o h, h(zeta) = zeta + h2 + h3, N_ours = Dh^-1 N_true o h. The gauge
    W_R^H E K_m = 0 at kept (j, m) fixes h2_{j,m} = -w_j^H E K_true,m (h2 = 0 at the
    non-resonant monomials) and h3_{j,m} = -w_j^H E [K_true,3 + DK_true,2 h2]_m, so
        N2_{j,m} = N2true + (lam_j - m.lam) h2_{j,m},
        N3_{j,m} = N3true + [DN2true h2 - Dh2 N2]_{j,m} + (lam_j - m.lam) h3_{j,m}.
    Everything in the zeta coordinates of the gauged eigenvectors.
    """
    s = scales(system, manifold)
    W, E = manifold.W, system.E
    lam4 = np.array([lam[0], np.conj(lam[0]), lam[1], np.conj(lam[1])])
    K_t = {m: v / np.prod(s ** np.array(m)) for m, v in system.K_true_coeffs().items()}
    N_t: dict = {}
    for name, (j, m) in DOUBLE_HOPF_TERMS.items():
        for jj, mm, val in ((j, m, coeffs_z.get(name, 0)),
                            (j ^ 1, (m[1], m[0], m[3], m[2]), np.conj(coeffs_z.get(name, 0)))):
            N_t.setdefault(mm, np.zeros(4, complex))[jj] = s[jj] * val / np.prod(s ** np.array(mm))
    kept = {(j, m) for j, m in DOUBLE_HOPF_TERMS.values()}
    kept |= {(j ^ 1, (m[1], m[0], m[3], m[2])) for j, m in kept}
    deg = {m: sum(m) for m in N_t}
    h2 = {m: np.zeros(4, complex) for m in N_t if deg[m] == 2}
    N2_t = {m: N_t[m] for m in h2}
    N2 = {}
    for m in h2:
        for j in range(4):
            if (j, m) in kept:
                h2[m][j] = -np.vdot(W[:, j], E @ K_t[m])
        N2[m] = N2_t[m] + (lam4 - np.dot(m, lam4)) * h2[m]
    K2_t = {m: v for m, v in K_t.items() if sum(m) == 2}
    DK2h2 = derivative_along(K2_t, h2, 3)
    DN2h2 = derivative_along(N2_t, h2, 3)
    Dh2N2 = derivative_along(h2, N2, 3)
    out = {}
    for name, (j, m) in DOUBLE_HOPF_TERMS.items():
        if sum(m) == 2:
            out[name] = N2[m][j]
            continue
        h3 = -np.vdot(W[:, j], E @ (K_t[m] + DK2h2.get(m, 0)))
        out[name] = (N_t[m][j] + DN2h2.get(m, np.zeros(4))[j] - Dh2N2.get(m, np.zeros(4))[j]
                     + (lam4[j] - np.dot(m, lam4)) * h3)
    return out


@pytest.mark.parametrize("lam_L, lam_H", [(1j, 2j), (0.02 + 1j, -0.01 + 2.03j)],
                         ids=["exact-1:2", "detuned"])
def test_one_two_all_coefficients(lam_L, lam_H):
    """All six coefficients of Eq. (44) against the reparameterized construction
    (random linear + quadratic + cubic maps, 10-D, E != I), exact and detuned."""
    system = models.one_two_system(COEFFS, lam_L, lam_H, seed=7)
    nf = double_hopf_normal_form(system.E, system.L, system.F2, system.F3, lam_L, lam_H, "1:2")
    expected = predicted_one_two(system, nf.manifold, COEFFS, (lam_L, lam_H))
    for name, value in nf.coefficients.items():
        assert abs(value - expected[name]) < 1e-8, name
    assert np.allclose(nf.eigenvalues, (lam_L, lam_H), atol=1e-10)


def test_one_two_gauge_invariants():
    """At exact 1:2, (2 a_LL + a_HL)/(c d), a_HH / Re a_LH, |c|^2 / Re a_LH do not depend
    on the eigenvector scale/phase nor on the (random) near-identity map: recovered to
    1e-6. Scaled by rho, omega0 (Eq. 43) they scale like rho^0 / omega0^1,
    omega0^0 and omega0^-1."""
    system = models.one_two_system(COEFFS, 1j, 2j, seed=11)
    rho, omega0 = 0.37, 1.9
    nf = double_hopf_normal_form(system.E, system.L, system.F2, system.F3, 1j, 2j,
                                 resonance="1:2", rho=rho, omega0=omega0)
    got = invariants(nf.coefficients)
    ref = invariants(COEFFS) * np.array([omega0, 1.0, 1.0 / omega0])
    assert np.max(np.abs(got - ref) / np.abs(ref)) < 1e-6
    # arg(c d) and arg(a_HH) are rotation- and map-invariant as well
    cd = nf.coefficients["c"] * nf.coefficients["d"]
    assert abs(np.angle(cd / (COEFFS["c"] * COEFFS["d"]))) < 1e-6
    assert abs(np.angle(nf.coefficients["a_HH"] / COEFFS["a_HH"])) < 1e-6
    # a_HL / a_LL is invariant under the linear gauge only: the random quadratic map
    # moves a_LL by X and a_HL by -2X (docs/normal-form.md), visibly.
    ratio = nf.coefficients["a_HL"] / nf.coefficients["a_LL"]
    assert abs(ratio - COEFFS["a_HL"] / COEFFS["a_LL"]) > 1e-3


def test_one_two_resonance_free_map_recovers_all_ratios():
    """Without a near-identity map (q = c = 0) the only freedom is the linear gauge, and
    the issue's combinations c d / a_LL, a_HL / a_LL, a_LH / a_HH and the arguments of
    the four saturation coefficients are all recovered."""
    system = models.one_two_system(COEFFS, 1j, 2j, seed=13, q_scale=0.0, c_scale=0.0)
    nf = double_hopf_normal_form(system.E, system.L, system.F2, system.F3, 1j, 2j)
    c = nf.coefficients
    for got, ref in ((c["c"] * c["d"] / c["a_LL"], COEFFS["c"] * COEFFS["d"] / COEFFS["a_LL"]),
                     (c["a_HL"] / c["a_LL"], COEFFS["a_HL"] / COEFFS["a_LL"]),
                     (c["a_LH"] / c["a_HH"], COEFFS["a_LH"] / COEFFS["a_HH"])):
        assert abs(got - ref) < 1e-6 * abs(ref)
    for name in ("a_LL", "a_LH", "a_HL", "a_HH"):
        assert abs(np.angle(c[name] / COEFFS[name])) < 1e-6


def test_non_resonant_double_hopf():
    """resonance=None at frequencies 1 : sqrt(5): the four saturation coefficients are
    unique at the double-Hopf point, recovered exactly after the linear gauge."""
    coeffs = {k: v for k, v in COEFFS.items() if k.startswith("a_")}
    lam_L, lam_H = 1j, np.sqrt(5) * 1j
    system = models.one_two_system(coeffs, lam_L, lam_H, seed=17)
    nf = double_hopf_normal_form(system.E, system.L, system.F2, system.F3, lam_L, lam_H, None)
    assert set(nf.coefficients) == {"a_LL", "a_LH", "a_HL", "a_HH"}
    s = scales(system, nf.manifold)
    for name, value in nf.coefficients.items():
        j, m = DOUBLE_HOPF_TERMS[name]
        assert abs(to_construction(value, j, m, s) - coeffs[name]) < 1e-8


def test_non_resonant_policy_rejects_exact_one_two():
    system = models.one_two_system(COEFFS, 1j, 2j, seed=7)
    with pytest.raises(AnalysisInputError, match="resonant"):
        double_hopf_normal_form(system.E, system.L, system.F2, system.F3, 1j, 2j, None)


def test_eigenvector_rotation_moves_phases_as_documented():
    """Eq. (79) references rotated by e^{ia}, e^{ib}: c -> c e^{i(b-2a)}, d -> d e^{i(2a-b)}
    (zeta_L -> e^{-ia} zeta_L ...), the a's and the quotient field (Eq. 46) unchanged."""
    system = models.one_two_system(COEFFS, 1j, 2j, seed=7)
    args = (system.E, system.L, system.F2, system.F3, 1j, 2j)
    nf0 = double_hopf_normal_form(*args)
    V, W = nf0.manifold.V, nf0.manifold.W
    a, b = 0.7, -1.1
    ref = ((V[:, 0] * np.exp(1j * a), W[:, 0] * np.exp(1j * a)),
           (V[:, 2] * np.exp(1j * b), W[:, 2] * np.exp(1j * b)))
    nf1 = double_hopf_normal_form(*args, reference=ref)
    assert abs(np.vdot(ref[0][1], system.E @ nf1.manifold.V[:, 0]) - 1.0) < 1e-12
    c0, c1 = nf0.coefficients, nf1.coefficients
    assert abs(c1["c"] - c0["c"] * np.exp(1j * (b - 2 * a))) < 1e-10
    assert abs(c1["d"] - c0["d"] * np.exp(1j * (2 * a - b))) < 1e-10
    for name in ("a_LL", "a_LH", "a_HL", "a_HH"):
        assert abs(c1[name] - c0[name]) < 1e-10
    q0 = nf0.quotient(0.3, 0.2, 0.4)
    q1 = nf1.quotient(0.3, 0.2, 0.4 - (b - 2 * a))
    assert np.allclose(q0, q1, atol=1e-12)


# ------------------------------------------- invariance residual, reconstruction

def test_invariance_residual_is_quartic():
    """Eq. (41b) residual of the cubic parameterization: log-log slope 4 +/- 0.2."""
    system = models.one_two_system(COEFFS, 0.02 + 1j, -0.01 + 2.03j, seed=7)
    nf = double_hopf_normal_form(system.E, system.L, system.F2, system.F3, 1j, 2j)
    z0 = np.array([0.8 + 0.3j, 0.8 - 0.3j, -0.2 + 0.5j, -0.2 - 0.5j])
    eps = np.logspace(-2.5, -1, 7)
    res = [np.linalg.norm(nf.invariance_residual(e * z0)) for e in eps]
    slope = np.polyfit(np.log(eps), np.log(res), 1)[0]
    assert abs(slope - 4.0) < 0.2


def reconstruction_errors(eps):
    """max_t |K(zeta(t)) - x(t)| over t in [0, 4 pi] for zeta(0) = eps zeta0, the full
    10-D descriptor system started from the same mapped state x(0) = K(zeta(0)) (Eq. 47-48)."""
    lam_L, lam_H = 0.02 + 1j, -0.01 + 2.03j
    system = models.one_two_system(COEFFS, lam_L, lam_H, seed=7)
    nf = double_hopf_normal_form(system.E, system.L, system.F2, system.F3, lam_L, lam_H)
    Einv = np.linalg.inv(system.E)
    T = 4 * np.pi
    t_eval = np.linspace(0, T, 81)

    def full(t, x):
        return Einv @ (system.L @ x + system.F2(x) + system.F3(x))

    def reduced(t, y):
        zL, zH = y[0] + 1j * y[1], y[2] + 1j * y[3]
        f = nf.N(np.array([zL, np.conj(zL), zH, np.conj(zH)]))
        return [f[0].real, f[0].imag, f[2].real, f[2].imag]

    zeta0 = np.array([0.6 + 0.2j, 0.6 - 0.2j, 0.3 - 0.4j, 0.3 + 0.4j])
    errors = []
    for e in eps:
        z = e * zeta0
        # tolerances far below the smallest truncation error (~1e-7 at eps = 0.01)
        sol_x = solve_ivp(full, (0, T), nf.K(z).real, method="DOP853", t_eval=t_eval,
                          rtol=1e-12, atol=1e-17)
        sol_z = solve_ivp(reduced, (0, T), [z[0].real, z[0].imag, z[2].real, z[2].imag],
                          method="DOP853", t_eval=t_eval, rtol=1e-12, atol=1e-17)
        zL = sol_z.y[0] + 1j * sol_z.y[1]
        zH = sol_z.y[2] + 1j * sol_z.y[3]
        x_nf = nf.K(np.stack([zL, zL.conj(), zH, zH.conj()], axis=-1)).real
        errors.append(np.max(np.abs(x_nf - sol_x.y.T)))
    return np.array(errors)


def test_reconstruction_error_rate():
    """K is invariant to O(eps^4) and N exact to O(eps^4) on it, so over a fixed horizon
    the state error is O(eps^4): predicted log-log slope 4 (relative error 3)."""
    eps = np.array([0.01, 0.02, 0.04])
    slope = np.polyfit(np.log(eps), np.log(reconstruction_errors(eps)), 1)[0]
    assert abs(slope - 4.0) < 0.3


# --------------------------------------------------------- quotient and inputs

def test_polar_quotient_matches_cartesian():
    """Eq. (46) against r' = Re(conj(z) z')/r, theta' = Im(z'/z) from Eq. (44)."""
    rng = np.random.default_rng(0)
    co = {k: complex(*rng.standard_normal(2)) for k in COEFFS}
    bL, bH, wL, delta = 0.01, -0.02, 0.9, 0.03
    wH = 2 * wL + delta
    rL, rH, thL, thH = 0.3, 0.2, 0.4, -1.3
    zL, zH = rL * np.exp(1j * thL), rH * np.exp(1j * thH)
    dzL = ((bL + 1j * wL) * zL + co["c"] * np.conj(zL) * zH
           + zL * (co["a_LL"] * rL**2 + co["a_LH"] * rH**2))
    dzH = (bH + 1j * wH) * zH + co["d"] * zL**2 + zH * (co["a_HL"] * rL**2 + co["a_HH"] * rH**2)
    ref = ((np.conj(zL) * dzL).real / rL, (np.conj(zH) * dzH).real / rH,
           (dzH / zH).imag - 2 * (dzL / zL).imag)
    got = polar_quotient(co, bL, bH, delta, rL, rH, thH - 2 * thL)
    assert np.allclose(got, ref, rtol=0, atol=1e-13)


def test_scaled_field_is_eq44():
    """N_hat(z) = N(rho z)/(rho omega0) equals Eq. (44) assembled from the reported
    coefficients and lam/omega0 (checks the Eq. 43 scaling and the kept set)."""
    system = models.one_two_system(COEFFS, 0.02 + 1j, -0.01 + 2.03j, seed=7)
    rho, omega0 = 0.05, 2.5
    nf = double_hopf_normal_form(system.E, system.L, system.F2, system.F3, 1j, 2j,
                                 rho=rho, omega0=omega0)
    c = nf.coefficients
    lL, lH = nf.scaled_eigenvalues
    zL, zH = 0.7 - 0.2j, -0.4 + 0.9j
    ref_L = (lL * zL + c["c"] * np.conj(zL) * zH
             + zL * (c["a_LL"] * abs(zL)**2 + c["a_LH"] * abs(zH)**2))
    ref_H = lH * zH + c["d"] * zL**2 + zH * (c["a_HL"] * abs(zL)**2 + c["a_HH"] * abs(zH)**2)
    got = nf.N_hat(np.array([zL, np.conj(zL), zH, np.conj(zH)]))
    assert np.allclose(got, [ref_L, np.conj(ref_L), ref_H, np.conj(ref_H)], rtol=1e-12, atol=0)
    assert abs(nf.detuning - 0.03 / omega0) < 1e-10


def test_multilinear_inputs_agree():
    """Callable, one-argument form (polarized) and tensor give the same complex values."""
    rng = np.random.default_rng(4)
    n = 5
    T3 = models.random_symmetric(rng, n, 3, 1.0)
    tri = lambda x, y, z: np.einsum("ijkl,j,k,l->i", T3, x, y, z)       # noqa: E731
    form = lambda x: tri(x, x, x)                                        # noqa: E731
    args = [rng.standard_normal(n) + 1j * rng.standard_normal(n) for _ in range(3)]
    ref = tri(*args)                           # direct complex einsum
    for F in (tri, form, T3):
        got = as_multilinear(F, n, 3, "F3")(*args)
        assert np.allclose(got, ref, rtol=1e-12, atol=1e-12)
    with pytest.raises(AnalysisInputError, match="symmetric"):
        as_multilinear(lambda x, y: x * y[0], n, 2, "F2")
    with pytest.raises(AnalysisInputError, match="shape"):
        as_multilinear(np.zeros((n, n)), n, 2, "F2")


def test_bad_input_raises():
    """Internal resonance with a noncritical mode, unknown policy, same pair twice, bad scale."""
    L = np.zeros((4, 4))
    L[:2, :2] = [[0.0, -1.0], [1.0, 0.0]]
    L[2:, 2:] = [[0.0, -2.0], [2.0, 0.0]]     # lam = 2i = (2, 0).lam: zeta^2 hits this mode
    with pytest.raises(AnalysisInputError, match="singular"):
        hopf_normal_form(np.eye(4), L, None, None, 1j)
    system = models.one_two_system(COEFFS, 1j, 2j, seed=7)
    args = (system.E, system.L, system.F2, system.F3)
    with pytest.raises(AnalysisInputError, match="resonance"):
        double_hopf_normal_form(*args, 1j, 2j, resonance="2:1")
    with pytest.raises(AnalysisInputError, match="same eigenvalue"):
        double_hopf_normal_form(*args, 1j, 1.01j)
    with pytest.raises(AnalysisInputError, match="rho"):
        double_hopf_normal_form(*args, 1j, 2j, rho=-1.0)


def test_jacobians_match_finite_differences():
    """DK and DN_hat (used by Floquet, Eq. 52) against central differences; K and N are
    polynomials in the four independent complex coordinates, so the O(h^2) truncation
    at h = 1e-5 is ~1e-10 relative; 1e-7 leaves room for rounding (1e-16 / h)."""
    system = models.one_two_system(COEFFS, 1j, 2j, seed=7)
    nf = double_hopf_normal_form(system.E, system.L, system.F2, system.F3, 1j, 2j,
                                 rho=0.3, omega0=1.7)
    z = np.array([0.4 + 0.1j, 0.4 - 0.1j, -0.2 + 0.3j, -0.2 - 0.3j])
    h = 1e-5
    fd_K = np.column_stack([(nf.K(z + h * e) - nf.K(z - h * e)) / (2 * h) for e in np.eye(4)])
    fd_N = np.column_stack([(nf.N_hat(z + h * e) - nf.N_hat(z - h * e)) / (2 * h)
                            for e in np.eye(4)])
    assert np.max(np.abs(nf.manifold.DK(z) - fd_K)) < 1e-7 * np.max(np.abs(fd_K))
    assert np.max(np.abs(nf.DN_hat(z) - fd_N)) < 1e-7 * np.max(np.abs(fd_N))
    # K is real on conjugate-symmetric coordinates (conjugate monomials are conjugated)
    x = nf.reconstruct(z)
    assert np.max(np.abs(x.imag)) < 1e-14 * np.max(np.abs(x))
