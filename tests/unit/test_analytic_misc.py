"""Tests of the Noh, Gresho-Chan and sound-wave reference solutions in lucy.analytic."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lucy.analytic import gresho_pressure, gresho_vphi, noh_profile, noh_shock_radius, sound_wave

SURFACE = {1: 2.0, 2: 2.0 * math.pi, 3: 4.0 * math.pi}


# --- Noh -------------------------------------------------------------------------------------


@pytest.mark.parametrize(("dim", "rho_post"), [(1, 4.0), (2, 16.0), (3, 64.0)])
def test_noh_post_shock_state(dim: int, rho_post: float) -> None:
    t = 0.6
    r_s = noh_shock_radius(t)
    assert r_s == pytest.approx(0.2)  # (gamma - 1) v0 t / 2 with gamma = 5/3
    rho, v, p = noh_profile(np.array([0.0, 0.5 * r_s, 0.999 * r_s, 1.001 * r_s, 1.0]), t, dim=dim)
    np.testing.assert_allclose(rho[:3], rho_post, rtol=1e-14)
    assert np.all(v[:3] == 0.0) and np.all(v[3:] == -1.0)
    np.testing.assert_allclose(p[:3], rho_post / 3.0, rtol=1e-14)  # e = v0^2/2, p = 2/3 rho e
    assert np.all(p[3:] == 0.0)
    np.testing.assert_allclose(rho[3:], (1.0 + t / np.array([1.001 * r_s, 1.0])) ** (dim - 1))


@pytest.mark.parametrize("dim", [1, 2, 3])
@pytest.mark.parametrize("gamma", [5.0 / 3.0, 1.4])
def test_noh_rankine_hugoniot(dim: int, gamma: float) -> None:
    """Mass, momentum and energy fluxes through the moving shock are continuous."""
    t, rho0, v0 = 1.0, 2.0, 0.5
    r_s = noh_shock_radius(t, gamma, v0)
    d = r_s / t  # shock speed
    rho, v, p = noh_profile(r_s * np.array([1 - 1e-12, 1 + 1e-12]), t, gamma, dim, rho0, v0)
    m = rho * (v - d)
    assert m[0] == pytest.approx(m[1], rel=1e-9)
    assert m[0] * (v[0] - d) + p[0] == pytest.approx(m[1] * (v[1] - d) + p[1], rel=1e-9)
    h = p / ((gamma - 1.0) * rho) + p / rho + 0.5 * (v - d) ** 2
    assert h[0] == pytest.approx(h[1], rel=1e-9)


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_noh_mass_conservation(dim: int) -> None:
    """Mass within r_b at t equals the initial mass within r_b + v0 t (the inflow)."""
    t, r_b, rho0, v0 = 0.9, 1.0, 1.5, 1.0
    x, w = np.polynomial.legendre.leggauss(200)
    r_s = noh_shock_radius(t, v0=v0)
    mass = 0.0
    for a, b in ((0.0, r_s), (r_s, r_b)):  # integrate each smooth piece separately
        r = 0.5 * (b - a) * x + 0.5 * (a + b)
        rho, _, _ = noh_profile(r, t, dim=dim, rho0=rho0, v0=v0)
        mass += 0.5 * (b - a) * np.sum(w * rho * SURFACE[dim] * r ** (dim - 1))
    expected = rho0 * SURFACE[dim] * (r_b + v0 * t) ** dim / dim
    assert mass == pytest.approx(expected, rel=1e-12)


def test_noh_initial_state_and_errors() -> None:
    rho, v, p = noh_profile(np.array([0.0, 0.5, 1.0]), 0.0, dim=3, rho0=2.0)
    np.testing.assert_array_equal(rho, 2.0)
    np.testing.assert_array_equal(v, -1.0)
    np.testing.assert_array_equal(p, 0.0)
    with pytest.raises(ValueError):
        noh_profile(np.array([0.1]), 1.0, dim=4)
    with pytest.raises(ValueError):
        noh_profile(np.array([0.1]), -1.0)


# --- Gresho-Chan ------------------------------------------------------------------------------


def test_gresho_velocity() -> None:
    r = np.array([0.0, 0.1, 0.2, 0.3, 0.4, 0.5])
    np.testing.assert_allclose(gresho_vphi(r), [0.0, 0.5, 1.0, 0.5, 0.0, 0.0], atol=1e-15)


def test_gresho_pressure_balance() -> None:
    """dP/dr = rho v_phi^2 / r (rho = 1) by central differences, away from the kinks."""
    r = np.linspace(0.005, 0.6, 400)
    r = r[(np.abs(r - 0.2) > 2e-3) & (np.abs(r - 0.4) > 2e-3)]
    h = 1e-6
    dpdr = (gresho_pressure(r + h) - gresho_pressure(r - h)) / (2 * h)
    np.testing.assert_allclose(dpdr, gresho_vphi(r) ** 2 / r, rtol=1e-7, atol=1e-8)


@pytest.mark.parametrize("p0", [5.0, 2.5])
def test_gresho_pressure_continuous_with_standard_constants(p0: float) -> None:
    eps = 1e-12
    for r_k in (0.2, 0.4):
        left, right = gresho_pressure(np.array([r_k - eps, r_k + eps]), p0)
        assert left == pytest.approx(right, abs=1e-10)
    assert gresho_pressure(0.0, p0) == pytest.approx(p0)
    assert gresho_pressure(0.2, p0) == pytest.approx(p0 + 0.5)
    # with p0 = 5: P = 3 + 4 ln 2 outside (Springel 2010; Hopkins 2015)
    assert gresho_pressure(1.0, p0) == pytest.approx(p0 - 2.0 + 4.0 * math.log(2.0))
    assert gresho_pressure(0.3, 5.0) == pytest.approx(9.0 + 12.5 * 0.09 - 6.0 + 4 * math.log(1.5))


# --- sound wave --------------------------------------------------------------------------------


def test_sound_wave_defaults() -> None:
    """rho0 = 1, P0 = 3/5, gamma = 5/3 give cs = 1: the wave moves one wavelength per unit t."""
    x = np.linspace(0.0, 1.0, 64, endpoint=False)
    rho0, v0, p0 = sound_wave(x, 0.0)
    rho1, v1, p1 = sound_wave(x, 1.0)
    for a, b in ((rho0, rho1), (v0, v1), (p0, p1)):
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-16)
    assert np.max(np.abs(rho0 - 1.0)) == pytest.approx(1e-4, rel=1e-2)
    np.testing.assert_allclose(p0 - 0.6, rho0 - 1.0, rtol=1e-9, atol=1e-15)  # cs^2 = 1
    np.testing.assert_allclose(v0, rho0 - 1.0, rtol=1e-9, atol=1e-15)  # v = cs drho/rho0
    # shifted by a quarter period after a quarter wavelength of travel
    np.testing.assert_allclose(sound_wave(x + 0.25, 0.25)[0], rho0, rtol=1e-12)


@pytest.mark.parametrize(
    "kwargs",
    [
        {},
        {"rho0": 2.0, "P0": 3.0, "gamma": 1.4, "amplitude": 1e-3, "wavelength": 0.5},
        {"rho0": 0.5, "cs": 0.3, "wavelength": 2.0},  # isothermal
    ],
)
def test_sound_wave_solves_linearised_equations(kwargs: dict) -> None:
    """d(drho)/dt + rho0 dv/dx = 0, rho0 dv/dt + dP/dx = 0 and dP = cs^2 drho."""
    rho0 = kwargs.get("rho0", 1.0)
    if "cs" in kwargs:
        cs = kwargs["cs"]
    else:
        cs = math.sqrt(kwargs.get("gamma", 5.0 / 3.0) * kwargs.get("P0", 0.6) / rho0)
    x = np.linspace(0.0, 3.0, 97)
    t, h, k = 0.37, 1e-5, 1e-5
    rho, v, p = sound_wave(x, t, **kwargs)
    rho_x, v_x, p_x = [
        (a - b) / (2 * h)
        for a, b in zip(sound_wave(x + h, t, **kwargs), sound_wave(x - h, t, **kwargs), strict=True)
    ]
    rho_t, v_t, p_t = [
        (a - b) / (2 * k)
        for a, b in zip(sound_wave(x, t + k, **kwargs), sound_wave(x, t - k, **kwargs), strict=True)
    ]
    amp = kwargs.get("amplitude", 1e-4)
    scale = rho0 * amp * cs * 2 * math.pi / kwargs.get("wavelength", 1.0)  # |d rho/dt|
    assert np.max(np.abs(rho_t + rho0 * v_x)) < 1e-5 * scale
    assert np.max(np.abs(rho0 * v_t + p_x)) < 1e-5 * scale * cs
    np.testing.assert_allclose(p_t, cs**2 * rho_t, rtol=1e-5, atol=1e-5 * scale * cs**2)
    # travels in +x: the density perturbation is advected, d/dt = -cs d/dx
    np.testing.assert_allclose(rho_t, -cs * rho_x, rtol=1e-5, atol=1e-5 * scale)
    if "cs" in kwargs:  # isothermal default background: P0 = rho0 cs^2
        np.testing.assert_allclose(p, cs**2 * rho, rtol=1e-12)
