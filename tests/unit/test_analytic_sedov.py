"""Tests of the Sedov-Taylor blast solution lucy.analytic.sedov."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lucy.analytic import sedov_alpha, sedov_profile, sedov_radius

CASES = [(g, d) for g in (1.4, 5.0 / 3.0) for d in (1, 2, 3)]
SURFACE = {1: 2.0, 2: 2.0 * math.pi, 3: 4.0 * math.pi}  # the whole line, circle, sphere


def test_xi0_gamma_5_3_spherical() -> None:
    """R = 1.15167 (E t^2/rho0)^(1/5) for gamma = 5/3 in 3D (the standard SPH test value)."""
    assert sedov_radius(1.0, 1.0, 1.0, 5.0 / 3.0, 3) == pytest.approx(1.15167, abs=1e-4)
    # the same constant through the scaling with t, E and rho0
    r = sedov_radius(2.0, 3.0, 0.5, 5.0 / 3.0, 3)
    assert r == pytest.approx(1.15167 * (3.0 * 4.0 / 0.5) ** 0.2, rel=1e-4)


def test_alpha_gamma_1_4_spherical_matches_kamm() -> None:
    """Kamm & Timmes (2007) / ExactPack: E = 0.851072 puts the gamma = 1.4 shock at R = 1."""
    assert sedov_alpha(1.4, 3) == pytest.approx(0.851072, rel=2e-6)
    assert sedov_radius(1.0, 0.851072, 1.0, 1.4, 3) == pytest.approx(1.0, rel=1e-6)


@pytest.mark.parametrize(("gamma", "dim"), CASES)
def test_post_shock_rankine_hugoniot(gamma: float, dim: int) -> None:
    t, E, rho0 = 0.7, 2.0, 0.3
    R = sedov_radius(t, E, rho0, gamma, dim)
    r_dot = 2.0 / (dim + 2.0) * R / t
    rho, v, p = sedov_profile(
        np.array([R * (1 - 1e-10), R, R * (1 + 1e-10)]), t, E, rho0, gamma, dim
    )
    # strong-shock jump conditions into a cold medium at rest
    expected = (
        rho0 * (gamma + 1.0) / (gamma - 1.0),
        2.0 * r_dot / (gamma + 1.0),
        2.0 * rho0 * r_dot**2 / (gamma + 1.0),
    )
    for got, exp in zip((rho, v, p), expected, strict=True):
        np.testing.assert_allclose(got[:2], exp, rtol=1e-8)
    assert (rho[2], v[2], p[2]) == (rho0, 0.0, 0.0)


@pytest.mark.parametrize(("gamma", "dim"), [*CASES, (2.0, 1), (2.0, 3), (7.0, 3), (3.0, 2)])
def test_energy_integral_equals_E(gamma: float, dim: int) -> None:
    """int (rho v^2/2 + p/(gamma-1)) dV over the blast equals E (1D: over -R < x < R)."""
    t, E, rho0 = 1.3, 2.5, 0.8
    R = sedov_radius(t, E, rho0, gamma, dim)
    x, w = np.polynomial.legendre.leggauss(200)
    edges = R * np.array([0.0, 0.5, 0.8, 0.95, 1.0])
    total = 0.0
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        r = 0.5 * (b - a) * x + 0.5 * (a + b)
        rho, v, p = sedov_profile(r, t, E, rho0, gamma, dim)
        dens = 0.5 * rho * v * v + p / (gamma - 1.0)
        total += 0.5 * (b - a) * np.sum(w * dens * SURFACE[dim] * r ** (dim - 1))
    assert total == pytest.approx(E, rel=1e-8)  # quadrature is good to ~1e-14


@pytest.mark.parametrize(("gamma", "dim"), CASES)
def test_self_similar_scaling(gamma: float, dim: int) -> None:
    """rho(r, 2t) = rho(r/2^d, t), v scales with R' ~ t^(d-1), p with R'^2 (d = 2/(dim+2))."""
    t, E, rho0 = 0.4, 1.0, 1.0
    d = 2.0 / (dim + 2.0)
    R2 = sedov_radius(2 * t, E, rho0, gamma, dim)
    assert R2 == pytest.approx(sedov_radius(t, E, rho0, gamma, dim) * 2**d, rel=1e-14)
    r = np.linspace(0.0, 1.2 * R2, 301)
    r = r[np.abs(r - R2) > 1e-9 * R2]  # rounding may put r/2^d on the other side of the shock
    rho2, v2, p2 = sedov_profile(r, 2 * t, E, rho0, gamma, dim)
    rho1, v1, p1 = sedov_profile(r / 2**d, t, E, rho0, gamma, dim)
    np.testing.assert_allclose(rho2, rho1, rtol=1e-10, atol=1e-300)
    np.testing.assert_allclose(v2, v1 * 2 ** (d - 1.0), rtol=1e-10, atol=1e-300)
    np.testing.assert_allclose(p2, p1 * 2 ** (2 * (d - 1.0)), rtol=1e-10, atol=1e-300)


@pytest.mark.parametrize(("gamma", "dim"), [*CASES, (2.0, 2), (7.0, 3), (1.1, 3)])
def test_profile_solves_euler_equations(gamma: float, dim: int) -> None:
    """Finite-difference residuals of continuity, momentum and entropy vanish in the interior.

    d(rho)/dt + v d(rho)/dr + rho (dv/dr + (dim-1) v/r) = 0,
    rho (dv/dt + v dv/dr) + dp/dr = 0, dp/dt + v dp/dr + gamma p (dv/dr + (dim-1) v/r) = 0.
    """
    t, E, rho0 = 1.0, 1.0, 1.0
    R = sedov_radius(t, E, rho0, gamma, dim)
    r_dot = 2.0 / (dim + 2.0) * R / t
    r = R * np.linspace(0.3, 0.98, 35)
    h, k = 1e-6 * R, 1e-6 * t

    def field(rr, tt):
        return np.array(sedov_profile(rr, tt, E, rho0, gamma, dim))

    f0 = field(r, t)
    f_r = (field(r + h, t) - field(r - h, t)) / (2 * h)
    f_t = (field(r, t + k) - field(r, t - k)) / (2 * k)
    rho, v, p = f0
    div = f_r[1] + (dim - 1) * v / r
    cont = f_t[0] + v * f_r[0] + rho * div
    mom = rho * (f_t[1] + v * f_r[1]) + f_r[2]  # force density: rho may be ~0 near r = 0
    ent = f_t[2] + v * f_r[2] + gamma * p * div
    rho2 = rho0 * (gamma + 1) / (gamma - 1)
    assert np.max(np.abs(cont)) < 1e-6 * rho2 * r_dot / R
    assert np.max(np.abs(mom)) < 1e-6 * rho0 * r_dot**2 / R
    assert np.max(np.abs(ent)) < 1e-6 * rho0 * r_dot**3 / R


@pytest.mark.parametrize(("gamma", "dim"), [*CASES, (2.0, 3), (7.0, 3)])
def test_centre_is_finite(gamma: float, dim: int) -> None:
    """rho -> 0 and v -> 0 at the centre, p tends to a finite value; no NaN, inf or warning."""
    R = sedov_radius(1.0, 1.0, 1.0, gamma, dim)
    r = R * np.array([0.0, 1e-300, 1e-100, 1e-12, 1e-6, 1e-3, 1e-2])
    with np.errstate(all="raise", under="ignore"):
        rho, v, p = sedov_profile(r, 1.0, 1.0, 1.0, gamma, dim)
    assert np.all(np.isfinite(rho) & np.isfinite(v) & np.isfinite(p))
    assert rho[0] == 0.0 and v[0] == 0.0
    assert np.all(np.diff(rho) >= 0.0) and np.all(np.diff(v) >= 0.0)
    if gamma == 7.0:  # the singular gamma = 7 case has p ~ r^3, p(0) = 0
        assert p[0] == 0.0
    else:
        assert p[0] > 0.0
        np.testing.assert_allclose(p[:5], p[0], rtol=1e-9)
    # deep interior is hot and tenuous: far below the post-shock density
    assert rho[-1] < 0.1 * (gamma + 1) / (gamma - 1)


def test_special_gammas_are_continuous() -> None:
    """gamma = 2 (omega3) and gamma = 7 in 3D (omega1) join their neighbours smoothly."""
    for dim in (1, 2, 3):
        a = [sedov_alpha(g, dim) for g in (2.0 - 1e-6, 2.0, 2.0 + 1e-6)]
        assert a[0] > a[1] > a[2]
        assert abs(a[0] - a[2]) < 1e-5 * a[1]
        r = np.linspace(0.05, 1.0, 20) * sedov_radius(1.0, 1.0, 1.0, 2.0, dim)
        ref = sedov_profile(r, 1.0, 1.0, 1.0, 2.0, dim)
        near = sedov_profile(r, 1.0, 1.0, 1.0, 2.0 + 1e-7, dim)
        for x, y in zip(ref, near, strict=True):
            np.testing.assert_allclose(x, y, rtol=1e-5)
    assert sedov_alpha(6.9999, 3) == pytest.approx(sedov_alpha(7.0, 3), rel=1e-4)
    # gamma = 7, 3D: singular family rho ~ r, v ~ r, p ~ r^3
    R = sedov_radius(1.0, 1.0, 1.0, 7.0, 3)
    rho, v, p = sedov_profile(np.array([0.25 * R, 0.5 * R]), 1.0, 1.0, 1.0, 7.0, 3)
    np.testing.assert_allclose([rho[1] / rho[0], v[1] / v[0], p[1] / p[0]], [2, 2, 8])


def test_invalid_input() -> None:
    with pytest.raises(ValueError):
        sedov_alpha(1.4, 4)
    with pytest.raises(ValueError):
        sedov_alpha(1.0, 3)
    with pytest.raises(NotImplementedError):
        sedov_alpha(8.0, 3)
    with pytest.raises(ValueError):
        sedov_profile(np.array([-1.0]), 1.0, 1.0, 1.0, 1.4, 3)
    with pytest.raises(ValueError):
        sedov_profile(np.array([1.0]), 0.0, 1.0, 1.0, 1.4, 3)
