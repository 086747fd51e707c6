"""The 26-state local nonlinear model of the wing (paper Eq. 40, Sec. V B).

    E x' = L x + F2(x, x) + F3(x, x, x),    x = [q, v, z_w] in R^(2 n_q + r_w)      (40)

(E, L) is the coupled reduced descriptor of Eq. (20-21) at one point
(eps_A, phi, U): structure, attachment, UVLM with the configuration's own
balanced wake (``zfold_mbs.coupling.primitives.coupled_model``). The
aerodynamic and inertial operators are held fixed at that point, as the
paper does: the only nonlinearity is the condensed structural restoring
force r(q) = K_s q + F2s(q, q) + F3s(q, q, q) of
``zfold_mbs.structure.restoring`` (Appendix D, hinge law Eq. 53a). It enters
the momentum rows M_e v' = -K_e q - C_e v + U C1 z_w - F2s(q, q) - F3s(q, q, q),
so in Eq. (40)

    F2(x, y) = -S F2s(x_q, y_q),   F3(x, y, z) = -S F3s(x_q, y_q, z_q),

S the injection of n_q forces into the v rows. The linear part of r is
already in K_e (``RestoringForce.K`` equals K_s, tested).

Observations (Sec. VI A): C (3, n) extracts the B3 tip twist (rotation of
the last station of the last component about its beam axis e_y, linear in
q through ``StructuralModel.dtheta_dq``) and the fold coordinates theta12,
theta23 [rad].
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from analyses.descriptor import assemble
from zfold_mbs.card import Card
from zfold_mbs.coupling.primitives import CoupledModel, coupled_model
from zfold_mbs.errors import InputError
from zfold_mbs.structure.restoring import RestoringForce, restoring_force

__all__ = ["OBSERVATIONS", "NonlinearModel", "WingPoint", "nonlinear_model", "wing_point_model"]

#: observation names, rows of ``NonlinearModel.C``
OBSERVATIONS = ("B3 tip twist", "theta12", "theta23")


@dataclass(frozen=True)
class WingPoint:
    """A scheduling point (eps_A, phi, V*) of the wing.

    Attributes
    ----------
    offset : eps_A
    fold_deg : phi [deg]
    vstar : V* = U / (b omega0)
    """

    offset: float
    fold_deg: float
    vstar: float

    def __post_init__(self):
        for name in ("offset", "fold_deg", "vstar"):
            value = getattr(self, name)
            if not np.isfinite(value):
                raise InputError(f"{name}: must be finite, got {value}")
        if self.vstar <= 0:
            raise InputError(f"vstar: must be > 0, got {self.vstar}")

    @property
    def fold(self) -> float:
        """phi [rad]."""
        return math.radians(self.fold_deg)

    def to_dict(self) -> dict:
        return {"offset": self.offset, "fold_deg": self.fold_deg, "vstar": self.vstar}


@dataclass(frozen=True, eq=False)
class NonlinearModel:
    """Eq. (40) at one point.

    Attributes
    ----------
    point : WingPoint
    speed : U [m/s]
    omega0 : reference frequency [rad/s]
    E, L : (n, n) descriptor pencil (Eq. 21), n = 2 n_q + r_w
    restoring : RestoringForce   the structural nonlinearity (labels = the model's q labels)
    C : (3, n) observation matrix, rows ``OBSERVATIONS`` [rad per state unit]
    coupled : CoupledModel
    """

    point: WingPoint
    speed: float
    omega0: float
    E: np.ndarray
    L: np.ndarray
    restoring: RestoringForce
    C: np.ndarray
    coupled: CoupledModel

    @property
    def n(self) -> int:
        return self.E.shape[0]

    @property
    def n_q(self) -> int:
        return self.restoring.n_q

    def F2(self, x, y) -> np.ndarray:
        """F2(x, y) of Eq. (40), real (n,) arguments -> (n,)."""
        out = np.zeros(self.n)
        nq = self.n_q
        out[nq : 2 * nq] = -np.einsum("ijk,j,k->i", self.restoring.F2, x[:nq], y[:nq])
        return out

    def F3(self, x, y, z) -> np.ndarray:
        """F3(x, y, z) of Eq. (40), real (n,) arguments -> (n,)."""
        out = np.zeros(self.n)
        nq = self.n_q
        out[nq : 2 * nq] = -np.einsum("ijkl,j,k,l->i", self.restoring.F3, x[:nq], y[:nq], z[:nq])
        return out

    def with_beta(self, beta: float) -> "NonlinearModel":
        """The same point with another hinge multiplier beta (Eq. 53a)."""
        import dataclasses

        return dataclasses.replace(self, restoring=self.restoring.with_beta(beta))

    def vector_field(self):
        """(f, jac): x' = E^-1 (L x + F2(x, x) + F3(x, x, x)) and its Jacobian, for ODE solvers."""
        nq = self.n_q
        Einv = np.linalg.inv(self.E)
        A = Einv @ self.L
        B = Einv[:, nq : 2 * nq]  # force injection into the momentum rows
        F2s, F3s = self.restoring.F2, self.restoring.F3

        # contractions as matrix products (F3s symmetric in its argument indices)
        F2m = F2s.reshape(nq * nq, nq)
        F3m = F3s.reshape(nq * nq * nq, nq)

        def dr_dq(q):
            """(r_nl(q), d r_nl / dq) of the nonlinear part of the restoring force."""
            f3q = (F3m @ q).reshape(nq * nq, nq)          # F3[i, j, k, l] q_l
            f3qq = (f3q @ q).reshape(nq, nq)              # F3[i, j, k, l] q_k q_l
            f2q = (F2m @ q).reshape(nq, nq)               # F2[i, j, k] q_k
            return f2q @ q + f3qq @ q, 2.0 * f2q + 3.0 * f3qq

        def f(t, x):
            return A @ x - B @ dr_dq(x[:nq])[0]

        def jac(t, x):
            J = A.copy()
            J[:, :nq] -= B @ dr_dq(x[:nq])[1]
            return J

        return f, jac


def _observation_matrix(coupled: CoupledModel, n: int) -> np.ndarray:
    sm = coupled.structure
    st = sm.stations
    tip = st.stations(sm.card.n_components - 1)[-1]
    C = np.zeros((3, n))
    C[0, : sm.n_q] = st.R0[tip][:, 1] @ sm.dtheta_dq[tip]
    C[1, sm.index("theta12")] = 1.0
    C[2, sm.index("theta23")] = 1.0
    return C


def nonlinear_model(coupled: CoupledModel, speed: float, restoring: RestoringForce,
                    point: WingPoint | None = None) -> NonlinearModel:
    """Eq. (40) from a linearized configuration, a speed U [m/s] and the restoring force.

    Raises InputError when the coordinates of the restoring force are not the model's.
    """
    sm = coupled.structure
    if tuple(restoring.labels) != tuple(sm.labels):
        raise InputError(f"restoring force coordinates {restoring.labels} differ from the model's {sm.labels}")
    if coupled.reduced is None:
        raise InputError("reduction.wake_order: the nonlinear model needs the reduced wake")
    omega0 = coupled.omega0
    if omega0 is None:
        raise InputError("model.reference_frequency_hz: the nonlinear model needs omega0")
    pen = assemble(coupled.reduced, float(speed))
    if point is None:
        conf = coupled.card.configuration
        point = WingPoint(conf.offset, math.degrees(conf.fold), float(speed) / (coupled.semichord * omega0))
    return NonlinearModel(point=point, speed=float(speed), omega0=float(omega0), E=pen.E, L=pen.L,
                          restoring=restoring, C=_observation_matrix(coupled, pen.E.shape[0]), coupled=coupled)


def wing_point_model(card: Card, point: WingPoint, beta: float = 0.25,
                     restoring: RestoringForce | None = None, wake_basis=None) -> NonlinearModel:
    """Eq. (40) of ``card`` at ``point`` (linearized afresh).

    The restoring tensors do not depend on the configuration (Eq. 65), so one
    ``restoring`` may be shared by several points (its beta is replaced).

    wake_basis : BalancedWake, optional
        Project the full-order wake with this basis (e.g. that of a neighbouring
        point: the common wake coordinates of Eq. 35) instead of the point's own
        balanced basis, so that states of the two points are comparable.
    """
    import dataclasses

    from analyses.descriptor import project_wake

    conf = card.with_configuration(offset=point.offset, fold_deg=point.fold_deg)
    if wake_basis is None:
        cm = coupled_model(conf)
    else:
        cm = coupled_model(conf, reduce=False)
        cm = dataclasses.replace(cm, reduced=project_wake(cm.full, wake_basis.V, wake_basis.W),
                                 wake_basis=wake_basis)
    rf = restoring_force(conf, beta=beta) if restoring is None else restoring.with_beta(beta)
    speed = point.vstar * cm.semichord * cm.omega0
    return nonlinear_model(cm, speed, rf, point)
