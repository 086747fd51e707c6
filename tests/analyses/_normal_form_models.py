"""Descriptor systems with a known normal form, built by construction (docs/references.md Sec. 5).

Start from normal-form coordinates u in R^n: the first 2p entries are the
real and imaginary parts of p complex amplitudes obeying a chosen normal
form, the rest are stable modes coupled only through terms that vanish on
u_s = 0 (so {u_s = 0} stays invariant and carries the chosen dynamics).
Apply the near-identity polynomial map y = u + Q(u, u) + C(u, u, u), then
the linear maps x = S y and a left multiplier M:

    E = M S^-1,  L = M A S^-1,  F2(x, x) = M g2(S^-1 x),  F3(x, x, x) = M g3(S^-1 x),

where y' = A y + g2(y) + g3(y) + O(|y|^4) is the chain-rule transform of
u' = f(u) (terms through cubic order kept exactly; see ``_transformed_forms``).
The exact parameterization of the invariant manifold in the complex
normal-form coordinates z_full = (z_1, conj z_1, ...) is then the
polynomial K_true(z) = S (u + Q(u, u) + C(u, u, u)), u = Phi z_full.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Embedded:
    E: np.ndarray
    L: np.ndarray
    F2: object          # one-argument quadratic form x -> F2(x, x)
    F3: object          # one-argument cubic form x -> F3(x, x, x)
    S: np.ndarray
    Phi: np.ndarray     # (n, 2p) complex: u = Phi z_full
    Q: np.ndarray       # (n, n, n) symmetric
    C: np.ndarray       # (n, n, n, n) symmetric
    lam: np.ndarray     # (p,) normal-form eigenvalues

    def K_true_coeffs(self):
        """Monomial coefficients {m: (n,)} of K_true through cubic order."""
        from analyses.normal_form.polynomial import monomials, unit
        k = self.Phi.shape[1]
        cols = [self.Phi[:, i] for i in range(k)]
        out = {unit(k, i): self.S @ cols[i] for i in range(k)}
        for deg, T in ((2, self.Q), (3, self.C)):
            for m in monomials(k, deg):
                idx = [i for i, e in enumerate(m) for _ in range(e)]
                # coefficient of z^m in T(Phi z, ..., Phi z): sum over distinct orderings
                val = np.zeros(len(self.S), complex)
                for perm in set(_perms(idx)):
                    val = val + _contract(T, [cols[i] for i in perm])
                out[m] = self.S @ val
        return out


def _perms(idx):
    import itertools
    return itertools.permutations(idx)


def _contract(T, vecs):
    out = T
    for v in reversed(vecs):
        out = out @ v
    return out


def random_symmetric(rng, n, order, scale):
    import itertools
    T = rng.standard_normal((n,) * (order + 1)) * scale
    perms = list(itertools.permutations(range(1, order + 1)))
    return sum(np.transpose(T, (0,) + p) for p in perms) / len(perms)


def _transformed_forms(A, f2, f3, Q, C):
    """Quadratic and cubic forms of y' = g(y) for y = u + Q(u,u) + C(u,u,u), u' = A u + f2 + f3.

    u(y) = y - Q(y,y) + 2 Q(y, Q(y,y)) - C(y,y,y) + O(4) and
    y' = (I + 2 Q(u, .) + 3 C(u, u, .)) f(u); collecting orders:
      g2 = -A Q(y,y) + f2(y) + 2 Q(y, A y)
      g3 = A [2 Q(y, Q(y,y)) - C(y,y,y)] - 2 f2(y, Q(y,y)) + f3(y)
           - 2 Q(Q(y,y), A y) - 2 Q(y, A Q(y,y)) + 2 Q(y, f2(y)) + 3 C(y, y, A y)
    with f2(a, b) the polarized bilinear map of the form f2.
    """
    def Qb(a, b):
        return np.einsum("ijk,j,k->i", Q, a, b)

    def Ct(a, b, c):
        return np.einsum("ijkl,j,k,l->i", C, a, b, c)

    def f2b(a, b):
        return (f2(a + b) - f2(a - b)) / 4.0

    def g2(y):
        return -A @ Qb(y, y) + f2(y) + 2 * Qb(y, A @ y)

    def g3(y):
        qy = Qb(y, y)
        return (A @ (2 * Qb(y, qy) - Ct(y, y, y)) - 2 * f2b(y, qy) + f3(y)
                - 2 * Qb(qy, A @ y) - 2 * Qb(y, A @ qy) + 2 * Qb(y, f2(y)) + 3 * Ct(y, y, A @ y))
    return g2, g3


def embed(A, f2, f3, Q, C, S, M, Phi, lam) -> Embedded:
    """Physical descriptor system from the normal-form field u' = A u + f2(u) + f3(u)."""
    g2, g3 = _transformed_forms(A, f2, f3, Q, C)
    Sinv = np.linalg.inv(S)
    return Embedded(E=M @ Sinv, L=M @ A @ Sinv,
                    F2=lambda x: M @ g2(Sinv @ x), F3=lambda x: M @ g3(Sinv @ x),
                    S=S, Phi=Phi, Q=Q, C=C, lam=np.asarray(lam))


def _rot(lam):
    return np.array([[lam.real, -lam.imag], [lam.imag, lam.real]])


def _stable_block(rng, n_s):
    """Stable linear modes: a random matrix with spectrum in Re < -0.3."""
    B = rng.standard_normal((n_s, n_s))
    ev = np.linalg.eigvals(B)
    return B - (ev.real.max() + 0.3 + rng.uniform()) * np.eye(n_s)


def _coupling_form(rng, n, n_c, scale):
    """Quadratic form with every term bilinear in (u_c, u_s): vanishes on u_s = 0."""
    G = rng.standard_normal((n, n_c, n - n_c)) * scale
    return lambda u: np.einsum("ijk,j,k->i", G, u[:n_c], u[n_c:])


def _phi(n, p):
    """u = Phi z_full with z_j = u_{2j} + i u_{2j+1}."""
    Phi = np.zeros((n, 2 * p), complex)
    for j in range(p):
        Phi[2 * j, 2 * j], Phi[2 * j, 2 * j + 1] = 0.5, 0.5
        Phi[2 * j + 1, 2 * j], Phi[2 * j + 1, 2 * j + 1] = -0.5j, 0.5j
    return Phi


def _random_linear_maps(rng, n):
    S = np.eye(n) + 0.4 * rng.standard_normal((n, n))
    M = np.eye(n) + 0.4 * rng.standard_normal((n, n))
    return S, M


def stuart_landau_system(a, seed=0, n=6, q_scale=0.3, c_scale=0.0, l=-1.0):
    """z' = (a + i) z + l z|z|^2 embedded in an n-dim descriptor system."""
    rng = np.random.default_rng(seed)
    lam = complex(a, 1.0)
    A = np.zeros((n, n))
    A[:2, :2] = _rot(lam)
    A[2:, 2:] = _stable_block(rng, n - 2)
    coupling = _coupling_form(rng, n, 2, 0.5)

    def f3(u):
        z = u[0] + 1j * u[1]
        w = l * z * abs(z) ** 2
        out = np.zeros(n)
        out[0], out[1] = w.real, w.imag
        return out

    Q = random_symmetric(rng, n, 2, q_scale)
    C = random_symmetric(rng, n, 3, c_scale)
    S, M = _random_linear_maps(rng, n)
    return embed(A, coupling, f3, Q, C, S, M, _phi(n, 1), [lam])


def one_two_system(coeffs, lam_L, lam_H, seed=0, n=10, q_scale=0.3, c_scale=0.2):
    """Eq. (44a-b) with dimensional coefficients ``coeffs`` embedded in n dims."""
    rng = np.random.default_rng(seed)
    A = np.zeros((n, n))
    A[:2, :2] = _rot(lam_L)
    A[2:4, 2:4] = _rot(lam_H)
    A[4:, 4:] = _stable_block(rng, n - 4)
    coupling = _coupling_form(rng, n, 4, 0.5)
    c, d = coeffs.get("c", 0.0), coeffs.get("d", 0.0)

    def pack(wL, wH):
        out = np.zeros(n)
        out[:4] = wL.real, wL.imag, wH.real, wH.imag
        return out

    def f2(u):
        zL, zH = u[0] + 1j * u[1], u[2] + 1j * u[3]
        return pack(c * np.conj(zL) * zH, d * zL**2) + coupling(u)

    def f3(u):
        zL, zH = u[0] + 1j * u[1], u[2] + 1j * u[3]
        rL2, rH2 = abs(zL) ** 2, abs(zH) ** 2
        return pack(zL * (coeffs["a_LL"] * rL2 + coeffs["a_LH"] * rH2),
                    zH * (coeffs["a_HL"] * rL2 + coeffs["a_HH"] * rH2))

    Q = random_symmetric(rng, n, 2, q_scale)
    C = random_symmetric(rng, n, 3, c_scale)
    S, M = _random_linear_maps(rng, n)
    return embed(A, f2, f3, Q, C, S, M, _phi(n, 2), [lam_L, lam_H])
