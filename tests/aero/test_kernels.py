"""Biot-Savart kernels against analytic filament formulas and quadrature."""
import numpy as np
import pytest

from aero import kernels
from aero.kernels import (grid_ring_normalwash, ring_velocity, segment_normalwash, segment_velocity,
                          semi_infinite_normalwash, semi_infinite_velocity, trailing_legs_velocity)


def _quadrature_velocity(p, a, b):
    # independent reference: Gauss-Legendre quadrature of dv = dl x r / (4 pi |r|^3)
    t, w = np.polynomial.legendre.leggauss(200)
    s = 0.5 * (t + 1.0)
    x = a + s[:, None] * (b - a)
    r = p - x
    dl = b - a
    integrand = np.cross(dl, r) / np.linalg.norm(r, axis=1)[:, None] ** 3
    return 0.5 * (w[:, None] * integrand).sum(axis=0) / (4 * np.pi)


def test_finite_segment_matches_quadrature_at_random_points():
    rng = np.random.default_rng(1)
    a, b = rng.normal(size=(3, 3)), rng.normal(size=(3, 3))
    p = rng.normal(size=(5, 3)) * 2.0
    v = segment_velocity(p, a, b)
    for i in range(5):
        for k in range(3):
            ref = _quadrature_velocity(p[i], a[k], b[k])
            # 200-point Gauss rule on a smooth integrand (points O(1) away): ~1e-12
            np.testing.assert_allclose(v[i, k], ref, rtol=1e-8, atol=1e-12)


def test_segment_midpoint_analytic_and_right_hand_rule():
    # segment along +y of length 2L; point at distance h on +x: v = 1/(4 pi h) * 2L/sqrt(L^2+h^2) along -z
    L, h = 0.7, 0.3
    v = segment_velocity(np.array([[h, 0.0, 0.0]]), np.array([[0, -L, 0.0]]), np.array([[0, L, 0.0]]))[0, 0]
    ref = 1.0 / (4 * np.pi * h) * 2 * L / np.hypot(L, h)
    np.testing.assert_allclose(v, [0.0, 0.0, -ref], rtol=1e-13, atol=1e-15)


def test_long_segment_tends_to_infinite_line():
    h = 0.5
    v = segment_velocity(np.array([[0, 0, h]]), np.array([[-1e5, 0, 0.0]]), np.array([[1e5, 0, 0.0]]))
    # error of the finite length is O((h/L)^2) = 2.5e-11
    np.testing.assert_allclose(v[0, 0, 1], -1 / (2 * np.pi * h), rtol=1e-9)


def test_semi_infinite_equals_long_segment_and_half_line():
    rng = np.random.default_rng(2)
    p = rng.normal(size=(4, 3))
    a = rng.normal(size=(2, 3))
    d = np.array([1.0, 0.2, -0.1]) / np.linalg.norm([1.0, 0.2, -0.1])
    far = a + 1e7 * d
    # the missing far part contributes O(r^2 / L^2) ~ 1e-14 relative
    np.testing.assert_allclose(semi_infinite_velocity(p, a, d), segment_velocity(p, a, far), rtol=1e-6, atol=1e-12)
    # at the start plane, a half line gives half the infinite-line speed: 1/(4 pi h)
    v = semi_infinite_velocity(np.array([[0, 0.4, 0.0]]), np.zeros((1, 3)), [1.0, 0, 0])
    np.testing.assert_allclose(np.linalg.norm(v), 1 / (4 * np.pi * 0.4), rtol=1e-13)


def test_square_ring_centre_and_orientation():
    s = 0.6
    ring = np.array([[[0, 0, 0], [s, 0, 0], [s, s, 0], [0, s, 0.0]]])  # counter-clockwise about +z
    v = ring_velocity(np.array([[s / 2, s / 2, 0.0]]), ring)[0, 0]
    np.testing.assert_allclose(v, [0, 0, 2 * np.sqrt(2) / (np.pi * s)], rtol=1e-13, atol=1e-15)


def test_core_cutoff_is_zero_on_the_line_only():
    a, b = np.array([[0.0, 0, 0]]), np.array([[1.0, 0, 0]])
    on = np.array([[0.5, 0, 0], [2.0, 0, 0], [0.0, 0, 0], [0.5, 1e-12, 0]])  # last one: h = 1e-12 |r0| < CORE_RELATIVE |r0|
    np.testing.assert_array_equal(segment_velocity(on, a, b), 0.0)
    np.testing.assert_array_equal(semi_infinite_velocity(on, a, [1.0, 0, 0]), 0.0)
    # outside the cut-off the exact filament value is returned (h = 1e-6: the cross
    # product loses ~1e-16/h = 1e-10 relative, hence rtol 1e-8)
    h = 1e-6
    v = segment_velocity(np.array([[0.5, h, 0]]), a, b)[0, 0, 2]
    np.testing.assert_allclose(v, 1 / (4 * np.pi * h) * 1 / np.hypot(0.5, h), rtol=1e-8)


def test_grid_incidence_equals_four_segments_per_ring_and_chunking(monkeypatch):
    rng = np.random.default_rng(3)
    V = np.stack(np.meshgrid(np.arange(4.0), np.arange(5.0), indexing="ij"), axis=-1)
    V = np.concatenate([V, rng.normal(scale=0.1, size=V.shape[:2] + (1,))], axis=-1)
    rings = np.stack([V[:-1, :-1], V[1:, :-1], V[1:, 1:], V[:-1, 1:]], axis=2).reshape(-1, 4, 3)
    p = rng.normal(size=(7, 3)) + [1.5, 2, 0.5]
    n = rng.normal(size=(7, 3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    ref = np.einsum("nrk,nk->nr", ring_velocity(p, rings), n)
    got = grid_ring_normalwash(p, n, V).reshape(7, -1)
    np.testing.assert_allclose(got, ref, rtol=1e-12, atol=1e-14)
    monkeypatch.setattr(kernels, "CHUNK_PAIRS", 5)  # forces chunks of one point
    np.testing.assert_array_equal(grid_ring_normalwash(p, n, V).reshape(7, -1), got)
    a, b = rng.normal(size=(3, 3)), rng.normal(size=(3, 3))
    np.testing.assert_allclose(segment_normalwash(p, n, a, b),
                               np.einsum("nmk,nk->nm", segment_velocity(p, a, b), n), rtol=1e-13)
    np.testing.assert_allclose(semi_infinite_normalwash(p, n, a, [1, 0, 0]),
                               np.einsum("nmk,nk->nm", semi_infinite_velocity(p, a, [1, 0, 0]), n), rtol=1e-13)


def test_trailing_legs_are_the_limit_of_a_long_ring():
    a, b = np.array([[0.0, 0, 0]]), np.array([[0.0, 1.0, 0]])
    L = 1e7
    ring = np.array([[a[0], a[0] + [L, 0, 0], b[0] + [L, 0, 0], b[0]]])
    p = np.array([[-0.3, 0.4, 0.2], [0.5, 0.5, -0.1]])
    ab = segment_velocity(p, a, b)[:, :, :]  # the ring's own a->b ... the strip ring has b->a
    legs = trailing_legs_velocity(p, a, b, [1.0, 0, 0])
    # ring = legs + segment b->a + far segment (1/L^2 ~ 1e-14)
    np.testing.assert_allclose(ring_velocity(p, ring), legs - ab, rtol=1e-7, atol=1e-12)


def test_bad_shapes_raise():
    from aero.errors import AeroInputError
    with pytest.raises(AeroInputError):
        segment_velocity(np.zeros((2, 2)), np.zeros((1, 3)), np.ones((1, 3)))
    with pytest.raises(AeroInputError):
        grid_ring_normalwash(np.zeros((1, 3)), np.zeros((1, 3)), np.zeros((1, 4, 3)))
