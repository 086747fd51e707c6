"""The numba loop behind :func:`zfold_mbs.plugin.force_element.station_kinematics` (Eq. 12, 66).

Imported on first use (importing numba costs ~1 s). The same arithmetic as the numpy
expression, in one pass over the elements and one over the stations instead of ~40 array
operations on (m, 3) temporaries (measured 0.21 ms -> ~0.02 ms for the baseline card's 670
stations, a time step's largest item after the Biot-Savart kernel); equal to round-off
(tested against the numpy path).
"""
import math

import numba
import numpy as np

__all__ = ["station_kinematics_loop"]


@numba.njit(cache=True, nogil=True, fastmath=False, error_model="numpy")
def station_kinematics_loop(pairs, element, a, b, alpha, xi, positions, frames, velocities, omegas,
                            with_rates, X, rho, V):  # pragma: no cover - compiled
    """X, rho, V (m, 3) of the stations from the beam-station states (see station_kinematics).

    Per element (pairs[e] = (pa, pb)): the relative rotation vector log(R_pa^T R_pb);
    per station: R(s) e_x = R_a exp(alpha hat(rel)) e_x by Rodrigues, r = (1 - alpha) r_a +
    alpha r_b, rho = xi R(s) e_x, X = r + rho and, with rates, V = (1 - alpha) v_a + alpha v_b +
    w x rho with w = (1 - alpha) w_a + alpha w_b."""
    n_e = pairs.shape[0]
    rel = np.empty((n_e, 3))
    for e in range(n_e):
        A = frames[pairs[e, 0]]
        B = frames[pairs[e, 1]]
        R = np.empty((3, 3))
        for i in range(3):
            for k in range(3):
                R[i, k] = A[0, i] * B[0, k] + A[1, i] * B[1, k] + A[2, i] * B[2, k]
        tr = ((R[0, 0] + R[1, 1] + R[2, 2]) - 1.0) / 2.0
        tr = min(max(tr, -1.0), 1.0)
        th = math.acos(tr)
        if th < 1e-6:
            f = 0.5 + th * th / 12.0
        else:
            f = th / (2.0 * math.sin(th))
        rel[e, 0] = f * (R[2, 1] - R[1, 2])
        rel[e, 1] = f * (R[0, 2] - R[2, 0])
        rel[e, 2] = f * (R[1, 0] - R[0, 1])
    for s in range(a.shape[0]):
        al = alpha[s]
        v0, v1, v2 = al * rel[element[s], 0], al * rel[element[s], 1], al * rel[element[s], 2]
        th = math.sqrt(v0 * v0 + v1 * v1 + v2 * v2)
        if th < 1e-6:
            ca = 1.0 - th * th / 6.0
            cb = 0.5 - th * th / 24.0
        else:
            ca = math.sin(th) / th
            cb = (1.0 - math.cos(th)) / (th * th)
        c0 = 1.0 + cb * (-(v1 * v1) - v2 * v2)
        c1 = ca * v2 + cb * (v0 * v1)
        c2 = -(ca * v1) + cb * (v0 * v2)
        Ra = frames[a[s]]
        one = 1.0 - al
        for d in range(3):
            ex = Ra[d, 0] * c0 + Ra[d, 1] * c1 + Ra[d, 2] * c2
            rho[s, d] = xi[s] * ex
            X[s, d] = (one * positions[a[s], d] + al * positions[b[s], d]) + rho[s, d]
        if with_rates:
            w0 = one * omegas[a[s], 0] + al * omegas[b[s], 0]
            w1 = one * omegas[a[s], 1] + al * omegas[b[s], 1]
            w2 = one * omegas[a[s], 2] + al * omegas[b[s], 2]
            r0, r1, r2 = rho[s, 0], rho[s, 1], rho[s, 2]
            V[s, 0] = (one * velocities[a[s], 0] + al * velocities[b[s], 0]) + (w1 * r2 - w2 * r1)
            V[s, 1] = (one * velocities[a[s], 1] + al * velocities[b[s], 1]) + (w2 * r0 - w0 * r2)
            V[s, 2] = (one * velocities[a[s], 2] + al * velocities[b[s], 2]) + (w0 * r1 - w1 * r0)
