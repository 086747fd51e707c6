"""Local total-degree-two primitive chart (Eq. 36, Appendix E after Eq. 78).

Each primitive matrix P (any shape, real or complex) sampled on a local
parameter box is represented as

    P(mu) ~ P00 + sum_a P_a mu_hat_a + sum_{a<=b} P_ab mu_hat_a mu_hat_b,
    mu_hat = (mu - center) / half_width,

the paper's Eq. (36) for the two parameters (eps_A, phi), written for any
number p of parameters. Derivatives with respect to the *physical*
parameters follow by the chain rule through the normalization,
d/dmu_a = (1 / half_width_a) d/dmu_hat_a (the displayed formula after
Eq. 78).

Stencils (normalized coordinates):

``"tensor"`` (default)
    the 3**p grid {-1, 0, 1}**p; 9 samples for 6 coefficients when p = 2,
    fitted by least squares. The three redundant samples make the fit
    residual a measure of the content the chart drops (mixed terms such as
    eps^2 phi or eps^2 phi^2; pure cubes eps^3 alias onto eps on three points
    and are invisible), and the symmetric grid keeps the fit invariant
    under mu_hat_a -> -mu_hat_a.
``"minimal"``
    1 + 2p + p(p-1)/2 points: the centre, the 2p axis points +-e_a and the
    diagonal points e_a + e_b (a < b); exactly as many samples as
    coefficients, so the chart interpolates and the residual is zero by
    construction (no diagnostic). Cheapest when samples are expensive.

Both stencils reproduce quadratic data exactly; for smooth data the chart
error inside a box of half-width h is O(h**3) and its derivative error
O(h**2).

:func:`pencil_actions` turns a chart of the primitive set into the pencil
(E, L) and its parameter derivatives (product rule of Eq. 20-21 via
:mod:`analyses.descriptor`, speed factors exact), and
:func:`eigenvalue_action` applies Eq. (37) to them
(:func:`analyses.sensitivity.eigenvalue_derivative`).
"""
from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from functools import cached_property
from itertools import combinations_with_replacement, product

import numpy as np

from analyses.descriptor import (PRIMITIVE_NAMES, Primitives, assemble, primitive_derivative,
                                 speed_derivative)
from analyses.errors import AnalysisInputError
from analyses.sensitivity import eigenvalue_derivative

__all__ = [
    "STENCILS",
    "ChartBox",
    "exponents",
    "stencil",
    "QuadraticChart",
    "fit_chart",
    "fit_chart_function",
    "ChartSet",
    "fit_chart_set",
    "PencilActions",
    "pencil_actions",
    "eigenvalue_action",
]

STENCILS = ("tensor", "minimal")


def _vector(name: str, value) -> np.ndarray:
    arr = np.atleast_1d(np.asarray(value, dtype=float))
    if arr.ndim != 1 or not np.all(np.isfinite(arr)):
        raise AnalysisInputError(f"{name} must be a finite 1-D array, got {value!r}")
    return arr


@dataclass(frozen=True)
class ChartBox:
    """Local parameter box: mu_hat = (mu - center) / half_width.

    Parameters
    ----------
    center : (p,) array
        Box centre in physical units (e.g. [eps_0, phi_0 in rad]).
    half_width : (p,) array
        Positive normalization widths, same units (the paper uses 0.05 and
        2.5 deg for (eps_A, phi)).
    """

    center: np.ndarray
    half_width: np.ndarray

    def __post_init__(self) -> None:
        center = _vector("center", self.center)
        width = _vector("half_width", self.half_width)
        if width.shape != center.shape:
            raise AnalysisInputError(
                f"half_width has shape {width.shape}, expected {center.shape} like center")
        if np.any(width <= 0.0):
            raise AnalysisInputError(f"half_width must be positive, got {width.tolist()}")
        object.__setattr__(self, "center", center)
        object.__setattr__(self, "half_width", width)

    @property
    def n_params(self) -> int:
        return self.center.size

    def normalize(self, mu) -> np.ndarray:
        """Normalized coordinates of physical point(s) mu, shape (..., p)."""
        return (self._point(mu) - self.center) / self.half_width

    def physical(self, mu_hat) -> np.ndarray:
        """Physical point(s) of normalized coordinates mu_hat, shape (..., p)."""
        return self.center + self.half_width * self._point(mu_hat)

    def _point(self, mu) -> np.ndarray:
        arr = np.asarray(mu, dtype=float)
        if arr.shape[-1:] != (self.n_params,):
            raise AnalysisInputError(
                f"parameter point has shape {arr.shape}, expected (..., {self.n_params})")
        return arr


def exponents(n_params: int) -> list[tuple[int, ...]]:
    """Monomial exponents of the total-degree-two basis, in coefficient order.

    Order: constant, the p linear terms, then the products mu_a mu_b (a <= b)
    in lexicographic order; for p = 2: 00, 10, 01, 20, 11, 02 as in Eq. (36).
    """
    basis = [(0,) * n_params]
    for a in range(n_params):
        e = [0] * n_params
        e[a] = 1
        basis.append(tuple(e))
    for a, b in combinations_with_replacement(range(n_params), 2):
        e = [0] * n_params
        e[a] += 1
        e[b] += 1
        basis.append(tuple(e))
    return basis


def stencil(n_params: int, kind: str = "tensor") -> np.ndarray:
    """Normalized sample points of a stencil, shape (n_samples, p)."""
    if kind == "tensor":
        return np.array(list(product((-1.0, 0.0, 1.0), repeat=n_params)))
    if kind == "minimal":
        eye = np.eye(n_params)
        pts = [np.zeros(n_params)]
        for a in range(n_params):
            pts += [eye[a], -eye[a]]
        for a in range(n_params):
            for b in range(a + 1, n_params):
                pts.append(eye[a] + eye[b])
        return np.array(pts)
    raise AnalysisInputError(f"stencil must be one of {STENCILS}, got {kind!r}")


def _basis(mu_hat: np.ndarray, expo: np.ndarray) -> np.ndarray:
    """Monomial values, shape (..., n_coef)."""
    return np.prod(mu_hat[..., None, :] ** expo, axis=-1)


def _basis_gradient(mu_hat: np.ndarray, expo: np.ndarray) -> np.ndarray:
    """d basis / d mu_hat, shape (p, n_coef) for a single point mu_hat (p,)."""
    p = mu_hat.size
    grad = np.zeros((p, expo.shape[0]))
    for a in range(p):
        lowered = expo.copy()
        lowered[:, a] -= 1
        factor = expo[:, a].astype(float)
        vals = np.prod(mu_hat[None, :] ** np.maximum(lowered, 0), axis=-1)
        grad[a] = np.where(factor > 0, factor * vals, 0.0)
    return grad


@dataclass(frozen=True)
class QuadraticChart:
    """One fitted primitive: P(mu) = sum_k coefficients[k] * monomial_k(mu_hat).

    Attributes
    ----------
    box : ChartBox
    coefficients : (n_coef, *shape) array
        Chart coefficients in the order of :func:`exponents` (P00, P10, P01,
        P20, P11, P02 for p = 2), in the units of P.
    stencil : str
    residual : float
        Relative least-squares residual ||S - S_fit||_F / ||S||_F over all
        stencil samples (0 when ||S|| = 0; identically 0 on the minimal
        stencil).
    """

    box: ChartBox
    coefficients: np.ndarray
    stencil: str
    residual: float

    def __post_init__(self) -> None:
        n_coef = len(exponents(self.box.n_params))
        if np.shape(self.coefficients)[:1] != (n_coef,):
            raise AnalysisInputError(
                f"coefficients has leading dimension {np.shape(self.coefficients)[:1]}, "
                f"expected {n_coef} for {self.box.n_params} parameters")

    @cached_property
    def _expo(self) -> np.ndarray:
        return np.array(exponents(self.box.n_params))

    @property
    def shape(self) -> tuple[int, ...]:
        return self.coefficients.shape[1:]

    def __call__(self, mu) -> np.ndarray:
        """Chart value at physical point mu (p,), shape ``self.shape``."""
        phi = _basis(self.box.normalize(mu), self._expo)
        return np.tensordot(phi, self.coefficients, axes=(-1, 0))

    def derivative(self, mu) -> np.ndarray:
        """Physical-parameter derivatives at mu (p,), shape (p, *shape).

        Row a is dP/dmu_a in units of P per unit of mu_a (chain rule through
        mu_hat = (mu - center) / half_width).
        """
        mu_hat = self.box.normalize(np.asarray(mu, dtype=float))
        if mu_hat.ndim != 1:
            raise AnalysisInputError(f"derivative takes one point (p,), got shape {mu_hat.shape}")
        grad = _basis_gradient(mu_hat, self._expo) / self.box.half_width[:, None]
        return np.tensordot(grad, self.coefficients, axes=(1, 0))


def fit_chart(box: ChartBox, samples, kind: str = "tensor") -> QuadraticChart:
    """Fit one primitive from its samples on the stencil of ``box``.

    Parameters
    ----------
    box : ChartBox
    samples : (n_samples, *shape) array_like, real or complex
        Values at ``box.physical(stencil(box.n_params, kind))``, in that order.
    kind : {"tensor", "minimal"}
    """
    pts = stencil(box.n_params, kind)
    data = np.asarray(samples)
    if data.ndim < 1 or data.shape[0] != pts.shape[0]:
        raise AnalysisInputError(
            f"samples has leading dimension {data.shape[:1]}, expected {pts.shape[0]} "
            f"for the {kind!r} stencil with {box.n_params} parameters")
    if not np.all(np.isfinite(data)):
        raise AnalysisInputError("samples contain non-finite values")
    expo = np.array(exponents(box.n_params))
    design = _basis(pts, expo)
    flat = data.reshape(pts.shape[0], -1)
    coef, *_ = np.linalg.lstsq(design, flat, rcond=None)
    scale = np.linalg.norm(flat)
    resid = np.linalg.norm(flat - design @ coef) / scale if scale > 0 else 0.0
    return QuadraticChart(box, coef.reshape((expo.shape[0],) + data.shape[1:]), kind,
                          float(resid))


def fit_chart_function(box: ChartBox, func: Callable[[np.ndarray], np.ndarray],
                       kind: str = "tensor") -> QuadraticChart:
    """Sample ``func(mu)`` (mu physical, (p,)) on the stencil and fit it."""
    pts = box.physical(stencil(box.n_params, kind))
    return fit_chart(box, np.array([np.asarray(func(mu)) for mu in pts]), kind)


@dataclass(frozen=True)
class ChartSet:
    """A dict of named primitive charts sharing one box and stencil.

    Typically the primitive set P = {A1, B1, C1, D1, Ddot1, Nq1, Nv, Ms, Cs, Ks}
    of Eq. (36); names are free.
    """

    box: ChartBox
    charts: Mapping[str, QuadraticChart]

    def evaluate(self, mu) -> dict[str, np.ndarray]:
        """All primitives at physical point mu (p,)."""
        return {name: chart(mu) for name, chart in self.charts.items()}

    def derivatives(self, mu) -> dict[str, np.ndarray]:
        """All physical-parameter derivatives at mu, each shaped (p, *shape)."""
        return {name: chart.derivative(mu) for name, chart in self.charts.items()}

    def derivative(self, mu, index: int) -> dict[str, np.ndarray]:
        """dP/dmu_index for every primitive at mu."""
        if not 0 <= index < self.box.n_params:
            raise AnalysisInputError(f"parameter index {index} outside 0..{self.box.n_params - 1}")
        return {name: d[index] for name, d in self.derivatives(mu).items()}

    @property
    def residuals(self) -> dict[str, float]:
        """Relative fit residual of each primitive."""
        return {name: chart.residual for name, chart in self.charts.items()}


def fit_chart_set(box: ChartBox, samples: Mapping[str, object] | Callable,
                  kind: str = "tensor") -> ChartSet:
    """Fit every named primitive at once.

    Parameters
    ----------
    samples : mapping name -> (n_samples, *shape) array, or callable
        Either the stencil samples of each primitive, or a function
        ``mu -> {name: matrix}`` evaluated once per stencil point.
    """
    if callable(samples):
        pts = box.physical(stencil(box.n_params, kind))
        evaluated = [samples(mu) for mu in pts]
        names = list(evaluated[0])
        for k, entry in enumerate(evaluated):
            if list(entry) != names:
                raise AnalysisInputError(
                    f"sample {k} has primitives {sorted(entry)}, expected {sorted(names)}")
        data = {name: np.array([np.asarray(e[name]) for e in evaluated]) for name in names}
    else:
        data = dict(samples)
    if not data:
        raise AnalysisInputError("samples names no primitive")
    return ChartSet(box, {name: fit_chart(box, value, kind) for name, value in data.items()})


@dataclass(frozen=True)
class PencilActions:
    """Pencil and its parameter actions at one point of a primitive chart.

    E, L : (n, n) pencil of Eq. (21); dE, dL : (p + 1, n, n) derivatives with
    respect to the p chart parameters (physical units, Appendix E) followed
    by the speed U [per m/s] (exact U, U^2 factors of Eq. 19).
    """

    E: np.ndarray
    L: np.ndarray
    dE: np.ndarray
    dL: np.ndarray


def pencil_actions(charts: ChartSet, mu, U: float) -> PencilActions:
    """(E, L) and their derivatives from a chart of the primitive set P.

    The chart supplies P(mu) and dP/dmu_a (Eq. 36 and the formula after
    Eq. 78); the assembly of Eq. (20)-(21) and its product rule are those of
    :mod:`analyses.descriptor`. ``charts`` must name exactly the primitives
    of :data:`analyses.descriptor.PRIMITIVE_NAMES`.
    """
    if set(charts.charts) != set(PRIMITIVE_NAMES):
        raise AnalysisInputError(
            f"charts names {sorted(charts.charts)}, expected {sorted(PRIMITIVE_NAMES)}")
    prims = Primitives(**charts.evaluate(mu))
    pencil = assemble(prims, U)
    grads = charts.derivatives(mu)
    dE, dL = [], []
    for a in range(charts.box.n_params):
        dEa, dLa = primitive_derivative(prims, U, {k: g[a] for k, g in grads.items()})
        dE.append(dEa)
        dL.append(dLa)
    dEU, dLU = speed_derivative(prims, U)
    return PencilActions(pencil.E, pencil.L, np.array(dE + [dEU]), np.array(dL + [dLU]))


def eigenvalue_action(actions: PencilActions, lam: complex, v, w) -> np.ndarray:
    """d lambda / d(mu_1 .. mu_p, U) of a simple eigenvalue, (p + 1,) complex (Eq. 37).

    v, w : (n,) right and left eigenvectors of L v = lam E v (any scaling;
    Eq. 37 is applied with the w^H E v denominator of
    :func:`analyses.sensitivity.eigenvalue_derivative`).
    """
    return np.array([complex(eigenvalue_derivative(actions.E, lam, v, w, dE, dL))
                     for dE, dL in zip(actions.dE, actions.dL)])
