"""Constructed primitive sets shared by the descriptor/eigen/tracking/flutter tests.

Nothing here is a reference value: the tests compare against independent
computations (analytic polynomials, finite differences, a second solver).
"""
import numpy as np

from analyses.descriptor import Primitives


def random_primitives(seed: int = 0, n_q: int = 6, m: int = 12, n_w: int = 20,
                      aero: float = 1.0) -> Primitives:
    """Physically shaped random set: SPD Ms, Ks; stable transport-chain wake with low-rank feedback.

    Structural frequencies ~1..n_q rad/s; Nq1 and D1 couple the modes through a
    non-symmetric aerodynamic stiffness, which produces coalescence flutter at
    speeds of order 1 m/s (the wake generator scales as U A1 with A1 ~ -1/dx).
    """
    rng = np.random.default_rng(seed)
    R = rng.standard_normal((n_q, n_q))
    Ms = np.eye(n_q) + 0.05 * R @ R.T
    Ks = np.diag((np.arange(1, n_q + 1) * 1.0) ** 2)
    Cs = 0.002 * Ks + 0.002 * Ms
    # transport chain: row k is fed by row k-1 at rate 1/dx, plus a small low-rank feedback
    dx = 0.3
    A1 = (-np.eye(n_w) + np.eye(n_w, k=-1)) / dx
    A1 -= 0.05 * np.outer(rng.standard_normal(n_w), rng.standard_normal(n_w)) / n_w
    B1 = np.zeros((n_w, m))
    B1[0] = rng.standard_normal(m) / dx
    B1 += 0.05 * rng.standard_normal((n_w, m))
    C1 = 0.1 * aero * rng.standard_normal((n_q, n_w)) * np.exp(-0.2 * np.arange(n_w))
    D1 = aero * rng.standard_normal((n_q, m)) / np.sqrt(m)
    Ddot1 = 0.02 * aero * rng.standard_normal((n_q, m)) / np.sqrt(m)
    Nq1 = rng.standard_normal((m, n_q)) / np.sqrt(n_q)
    # velocity sensitivity mostly -D1^T: the direct aero damping -U D1 Nv is then dissipative,
    # so the set is stable at low speed and loses stability through the stiffness coupling
    Nv = -0.5 * D1.T + 0.05 * rng.standard_normal((m, n_q)) / np.sqrt(n_q)
    return Primitives(A1=A1, B1=B1, C1=C1, D1=D1, Ddot1=Ddot1, Nq1=Nq1, Nv=Nv,
                      Ms=Ms, Cs=Cs, Ks=Ks)


# Typical section (plunge h up-positive, pitch alpha nose-up) with quasi-steady aero.
SECTION = dict(b=1.0, a=-0.6, x_alpha=0.1, r2=0.25, mass=40.0, omega_h=0.5, omega_a=1.0,
               rho=1.0, zeta=0.05)


def section_primitives(par=SECTION) -> Primitives:
    """2-DOF typical section in descriptor form: one port, no wake, D1/Ddot1 only.

    Normal-wash port u = U alpha - hdot + c alphadot, c = b(1/2 - a); lift
    L = 2 pi rho b U u + pi rho b^2 u_dot acting at the quarter chord, i.e. the
    pitch moment about the elastic axis is e L with e = b(1/2 + a).
    """
    b, a, xa, r2, mass = par["b"], par["a"], par["x_alpha"], par["r2"], par["mass"]
    wh, wa, rho, zeta = par["omega_h"], par["omega_a"], par["rho"], par["zeta"]
    c, e = b * (0.5 - a), b * (0.5 + a)
    S, I = -mass * xa * b, mass * r2 * b**2   # h up, CG aft of EA: coupling -m x_a b
    Ms = np.array([[mass, S], [S, I]])
    Ks = np.diag([mass * wh**2, I * wa**2])
    lift_arm = np.array([[1.0], [e]])
    return Primitives(A1=np.zeros((0, 0)), B1=np.zeros((0, 1)), C1=np.zeros((2, 0)),
                      D1=2 * np.pi * rho * b * lift_arm, Ddot1=np.pi * rho * b**2 * lift_arm,
                      Nq1=np.array([[0.0, 1.0]]), Nv=np.array([[-1.0, c]]),
                      Ms=Ms, Cs=np.diag([2 * zeta * mass * wh, 2 * zeta * I * wa]), Ks=Ks)


def section_characteristic(par=SECTION):
    """det(lam^2 M + lam C + K) of the section: list d, d[k] (a polynomial in U) multiplies lam^k.

    The equations of motion are written out by hand (not through Eq. 20):
      m h'' + S a'' + c_h h' + k_h h = L,   S h'' + I a'' + c_a a' + k_a a = e L,
      L = 2 pi rho b U (U a - h' + c a') + pi rho b^2 (U a' - h'' + c a'').
    The 2x2 determinant is expanded symbolically with numpy Polynomials in U.
    """
    P = np.polynomial.Polynomial
    b, a, xa, r2, mass = par["b"], par["a"], par["x_alpha"], par["r2"], par["mass"]
    wh, wa, rho, zeta = par["omega_h"], par["omega_a"], par["rho"], par["zeta"]
    c, e = b * (0.5 - a), b * (0.5 + a)
    S, I = -mass * xa * b, mass * r2 * b**2
    q1, q2 = 2 * np.pi * rho * b, np.pi * rho * b**2
    U = P([0.0, 1.0])
    one = P([1.0])
    # lift coefficients on (h, a; h', a'; h'', a'')
    Lk = [0 * one, q1 * U * U]                  # stiffness: 2 pi rho b U^2 a
    Lc = [-q1 * U, q1 * U * c + q2 * U]         # damping: -2pi rho b U h' + (2pi rho b U c + pi rho b^2 U) a'
    Lm = [-q2 * one, q2 * c * one]              # mass: -pi rho b^2 h'' + pi rho b^2 c a''
    arm = [1.0, e]
    Mm = [[mass * one - arm[0] * Lm[0], S * one - arm[0] * Lm[1]],
          [S * one - arm[1] * Lm[0], I * one - arm[1] * Lm[1]]]
    cs = [2 * zeta * mass * wh, 2 * zeta * I * wa]   # modal structural damping, diagonal
    Cm = [[(cs[i] if i == j else 0.0) * one - arm[i] * Lc[j] for j in range(2)] for i in range(2)]
    Km = [[(mass * wh**2 if i == j == 0 else I * wa**2 if i == j == 1 else 0.0) * one - arm[i] * Lk[j]
           for j in range(2)] for i in range(2)]
    # entries are polynomials in U; each entry of lam^2 M + lam C + K as a list over lam powers
    def entry(i, j):
        return [Km[i][j], Cm[i][j], Mm[i][j]]  # coefficient of lam^0, lam^1, lam^2

    def mul(p, q):
        out = [0 * one] * (len(p) + len(q) - 1)
        for k, pk in enumerate(p):
            for l, ql in enumerate(q):
                out[k + l] = out[k + l] + pk * ql
        return out

    return [x - y for x, y in zip(mul(entry(0, 0), entry(1, 1)), mul(entry(0, 1), entry(1, 0)))]


def section_hurwitz_flutter(par=SECTION) -> tuple[float, float]:
    """Flutter speed [m/s] and frequency [rad/s] of the section from the quartic (independent).

    See :func:`section_characteristic` for the hand-written equations of motion.
    An imaginary-axis root lam = i w of a0 lam^4 + a1 lam^3 + a2 lam^2 + a3 lam + a4
    exists where the Hurwitz minor Delta3 = a1 a2 a3 - a0 a3^2 - a1^2 a4 vanishes,
    with w^2 = a3 / a1; the smallest positive such root in U is the flutter speed.
    """
    a4, a3, a2, a1, a0 = section_characteristic(par)  # d[k] multiplies lam^k
    delta3 = a1 * a2 * a3 - a0 * a3**2 - a1**2 * a4
    roots = delta3.roots()
    cand = sorted(r.real for r in roots if abs(r.imag) < 1e-9 * max(1, abs(r)) and r.real > 1e-9
                  and (a3(r.real) / a1(r.real)) > 0)
    Uf = cand[0]
    return Uf, float(np.sqrt(a3(Uf) / a1(Uf)))


def match_distance(a, b) -> float:
    """Largest |a_i - b_pi(i)| under the optimal one-to-one pairing of two eigenvalue sets."""
    from scipy.optimize import linear_sum_assignment
    a, b = np.asarray(a), np.asarray(b)
    D = np.abs(a[:, None] - b[None, :])
    r, c = linear_sum_assignment(D)
    if a.size != b.size:
        raise ValueError("sets differ in size")
    return float(D[r, c].max())


def crossing_primitives(coupling: float = 1e-3) -> Primitives:
    """Two oscillators whose frequencies cross: omega_1 = 1, omega_2^2 = 2 - U^2 (cross at U = 1).

    The aerodynamic stiffness -U^2 D1 Nq1 = -U^2 diag(0, 1) softens only mode 2;
    damping differs (0.02 vs 0.06) so the eigenvalues pass each other at a
    distance ~0.02 while their frequencies swap order; `coupling` is a small
    stiffness coupling that keeps the eigenvectors slightly mixed.
    """
    D1 = np.diag([0.0, 1.0])
    return Primitives(A1=np.zeros((0, 0)), B1=np.zeros((0, 2)), C1=np.zeros((2, 0)),
                      D1=D1, Ddot1=np.zeros((2, 2)), Nq1=np.eye(2), Nv=np.zeros((2, 2)),
                      Ms=np.eye(2), Cs=np.diag([0.02, 0.06]),
                      Ks=np.array([[1.0, coupling], [coupling, 2.0]]))
