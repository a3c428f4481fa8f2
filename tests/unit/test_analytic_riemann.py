"""Tests of the exact Riemann solver lucy.analytic.riemann against Toro (2009), chapter 4."""

from __future__ import annotations

import numpy as np
import pytest

from lucy.analytic import exact_riemann, star_state

GAMMA = 1.4
SOD = (1.0, 0.0, 1.0, 0.125, 0.0, 0.1)


def _shock_density(rho: float, p: float, p_star: float, gamma: float = GAMMA) -> float:
    """Density behind a shock running into (rho, p) (Toro eqs. 4.50 / 4.57)."""
    g = (gamma - 1.0) / (gamma + 1.0)
    return rho * (p_star / p + g) / (g * p_star / p + 1.0)


def _toro_test5_state() -> tuple[float, ...]:
    """Toro's test 5 data: the right star state of test 3 | the left star state of test 4.

    Table 4.1 prints these rounded to six digits; Table 4.3 was evidently computed from the
    unrounded states (the rounded ones give p* = 1691.647, u* = 8.68977), so rebuild them.
    """
    p3, u3 = star_state(1.0, 0.0, 1000.0, 1.0, 0.0, 0.01, GAMMA)
    p4, u4 = star_state(1.0, 0.0, 0.01, 1.0, 0.0, 100.0, GAMMA)
    return (_shock_density(1.0, 0.01, p3), u3, p3, _shock_density(1.0, 0.01, p4), u4, p4)


# Toro (2009) Table 4.1 (data) and Table 4.3 (exact p*, u*, rho*_L, rho*_R)
TORO_TESTS = {
    1: (SOD, (0.30313, 0.92745, 0.42632, 0.26557)),
    2: ((1.0, -2.0, 0.4, 1.0, 2.0, 0.4), (0.00189, 0.00000, 0.02185, 0.02185)),
    3: ((1.0, 0.0, 1000.0, 1.0, 0.0, 0.01), (460.894, 19.5975, 0.57506, 5.99924)),
    4: ((1.0, 0.0, 0.01, 1.0, 0.0, 100.0), (46.0950, -6.19633, 5.99242, 0.57511)),
    5: (None, (1691.64, 8.68975, 14.2823, 31.0426)),
}
# number of decimals printed in Table 4.3 for each value
TORO_DECIMALS = {
    1: (5, 5, 5, 5),
    2: (5, 5, 5, 5),
    3: (3, 4, 5, 5),
    4: (4, 5, 5, 5),
    5: (2, 5, 4, 4),
}


def _agrees(value: float, printed: float, decimals: int) -> bool:
    """True if ``value`` rounds to ``printed`` (half a unit in the last printed place)."""
    return abs(value - printed) <= 0.5 * 10.0**-decimals * (1.0 + 1e-6)


@pytest.mark.parametrize("test", sorted(TORO_TESTS))
def test_star_state_matches_toro_table_4_3(test: int) -> None:
    data, expected = TORO_TESTS[test]
    data = _toro_test5_state() if data is None else data
    p_star, u_star = star_state(*data, GAMMA)
    # star densities from the sampled solution, just either side of the contact at x = u* t
    t = 0.01
    x = np.array([u_star * t - 1e-9, u_star * t + 1e-9])
    rho, vel, p, _ = exact_riemann(x, t, *data, GAMMA)
    got = (p_star, u_star, rho[0], rho[1])
    for value, printed, dec in zip(got, expected, TORO_DECIMALS[test], strict=True):
        assert _agrees(value, printed, dec), (test, value, printed)
    np.testing.assert_allclose(p, p_star, rtol=1e-12)
    np.testing.assert_allclose(vel, u_star, rtol=1e-12, atol=1e-12)


def _toro_f(p: float, rho: float, pk: float, gamma: float = GAMMA) -> float:
    """Toro's f_K(p) (eqs. 4.6-4.7), written out independently of the solver."""
    c = np.sqrt(gamma * pk / rho)
    if p > pk:
        a, b = 2.0 / ((gamma + 1.0) * rho), (gamma - 1.0) / (gamma + 1.0) * pk
        return (p - pk) * np.sqrt(a / (p + b))
    return 2.0 * c / (gamma - 1.0) * ((p / pk) ** ((gamma - 1.0) / (2.0 * gamma)) - 1.0)


def test_star_state_is_root_of_pressure_function() -> None:
    """p* solves f_L + f_R + u_R - u_L = 0 (Toro eq. 4.5) and gives u* of Toro eq. 4.9."""
    rng = np.random.default_rng(4)
    n_checked = 0
    while n_checked < 50:
        rho_l, rho_r = rng.uniform(0.1, 10.0, 2)
        p_l, p_r = 10.0 ** rng.uniform(-3.0, 3.0, 2)
        u_l, u_r = rng.uniform(-2.0, 2.0, 2)
        c_sum = np.sqrt(GAMMA * p_l / rho_l) + np.sqrt(GAMMA * p_r / rho_r)
        if 2.0 * c_sum / (GAMMA - 1.0) <= u_r - u_l:
            continue  # vacuum: no star state (tested separately)
        n_checked += 1
        p_star, u_star = star_state(rho_l, u_l, p_l, rho_r, u_r, p_r, GAMMA)
        f_l, f_r = _toro_f(p_star, rho_l, p_l), _toro_f(p_star, rho_r, p_r)
        assert abs(f_l + f_r + u_r - u_l) <= 1e-12 * (abs(u_l) + abs(u_r) + c_sum)
        assert u_star == pytest.approx(0.5 * (u_l + u_r) + 0.5 * (f_r - f_l), abs=1e-12)
        # the sampled solution is continuous in p and u across the contact at x = u* t
        x = np.array([u_star - 1e-9, u_star + 1e-9])
        _, vel, p, _ = exact_riemann(x, 1.0, rho_l, u_l, p_l, rho_r, u_r, p_r, GAMMA)
        np.testing.assert_allclose(p, p_star, rtol=1e-10)
        np.testing.assert_allclose(vel, u_star, rtol=1e-10, atol=1e-10)


def test_sod_sampled_values_at_t_0_2() -> None:
    """Sod tube, x0 = 0.5, t = 0.2: contact at 0.6855, shock at 0.8504."""
    x = np.array([0.1, 0.6, 0.75, 0.95])
    rho, vel, p, e = exact_riemann(x, 0.2, *SOD, GAMMA, x0=0.5)
    np.testing.assert_allclose(rho, [1.0, 0.42632, 0.26557, 0.125], atol=5e-6)
    np.testing.assert_allclose(p[1:3], 0.30313, atol=5e-6)
    np.testing.assert_allclose(vel[1:3], 0.92745, atol=5e-6)
    np.testing.assert_allclose(e, p / ((GAMMA - 1.0) * rho), rtol=1e-14)
    assert vel[0] == 0.0 and vel[3] == 0.0


def test_sod_rankine_hugoniot_across_shock() -> None:
    t, x0 = 0.2, 0.5
    p_star, u_star = star_state(*SOD, GAMMA)
    x = np.linspace(0.7, 1.0, 300_001)
    rho, vel, p, e = exact_riemann(x, t, *SOD, GAMMA, x0=x0)
    jump = np.flatnonzero(np.diff(rho) != 0.0)
    assert jump.size == 1  # the only discontinuity right of the contact is the shock
    x_shock = 0.5 * (x[jump[0]] + x[jump[0] + 1])
    i1, i2 = jump[0] + 1, jump[0]  # pre-shock (right) and post-shock (left) samples
    # shock speed from mass conservation, then momentum and energy must jump consistently
    s = (rho[i2] * vel[i2] - rho[i1] * vel[i1]) / (rho[i2] - rho[i1])
    assert x0 + s * t == pytest.approx(x_shock, abs=2e-6)
    m = rho[i1] * (vel[i1] - s)
    assert rho[i2] * (vel[i2] - s) == pytest.approx(m, rel=1e-12)
    mom = [rho[i] * (vel[i] - s) ** 2 + p[i] for i in (i1, i2)]
    assert mom[1] == pytest.approx(mom[0], rel=1e-12)
    ene = [e[i] + p[i] / rho[i] + 0.5 * (vel[i] - s) ** 2 for i in (i1, i2)]  # enthalpy form
    assert ene[1] == pytest.approx(ene[0], rel=1e-12)
    assert p[i2] == pytest.approx(p_star, rel=1e-14)
    assert vel[i2] == pytest.approx(u_star, rel=1e-14)


def _integrals(rho, vel, p, gamma, dx):
    energy = 0.5 * rho * vel**2 + p / (gamma - 1.0)
    return np.array([rho.sum(), (rho * vel).sum(), energy.sum()]) * dx


@pytest.mark.parametrize(
    "data",
    [
        SOD,
        (1.0, 0.75, 1.0, 0.125, 0.0, 0.1),  # Toro's modified Sod (sonic rarefaction)
        (1.0, -2.0, 0.4, 1.0, 2.0, 0.4),  # 123 problem
        (1.0, 0.0, 1000.0, 1.0, 0.0, 0.01),  # strong blast
        (5.99924, 19.5975, 460.894, 5.99242, -6.19633, 46.0950),  # shock collision
        (1.0, -5.0, 0.4, 1.0, 5.0, 0.4),  # vacuum generated
    ],
)
def test_conservation_of_mass_momentum_energy(data: tuple[float, ...]) -> None:
    """Box integrals at time t equal the initial ones plus the boundary fluxes times t."""
    rho_l, u_l, p_l, rho_r, u_r, p_r = data
    a, b, x0, t = -1.0, 1.0, 0.0, 0.5
    # keep all waves inside the box: rescale t by the fastest signal speed
    c_max = max(abs(u_l), abs(u_r)) + 3.0 * np.sqrt(GAMMA * max(p_l / rho_l, p_r / rho_r))
    t = min(t, 0.5 * (b - a) / 2.0 / c_max)
    n = 400_000
    dx = (b - a) / n
    x = a + (np.arange(n) + 0.5) * dx  # midpoint rule
    rho, vel, p, _ = exact_riemann(x, t, *data, GAMMA, x0=x0)
    # the boundary cells still hold the initial states
    assert rho[0] == rho_l and rho[-1] == rho_r

    def state(r, u, pr):
        return np.array([r, r * u, 0.5 * r * u * u + pr / (GAMMA - 1.0)])

    def flux(r, u, pr):
        e_tot = 0.5 * r * u * u + pr / (GAMMA - 1.0)
        return np.array([r * u, r * u * u + pr, u * (e_tot + pr)])

    initial = state(rho_l, u_l, p_l) * (x0 - a) + state(rho_r, u_r, p_r) * (b - x0)
    expected = initial + t * (flux(rho_l, u_l, p_l) - flux(rho_r, u_r, p_r))
    got = _integrals(rho, vel, p, GAMMA, dx)
    scale = np.abs(initial).max(axis=0) + 1.0
    # the midpoint-rule error is below (jump) * dx per discontinuity, ~1e-6 here
    np.testing.assert_allclose(got, expected, atol=2e-5 * scale)


@pytest.mark.parametrize(
    "data",
    [
        SOD,
        (1.0, 0.75, 1.0, 0.125, 0.0, 0.1),
        (0.3, 1.3, 2.0, 4.0, -0.2, 0.05),
        (1.0, -5.0, 0.4, 0.5, 5.0, 0.1),  # vacuum generated
        (1.0, 0.0, 1.0, 0.0, 0.0, 0.0),  # expansion into vacuum
    ],
)
def test_mirror_symmetry(data: tuple[float, ...]) -> None:
    """Swapping the states and reversing velocities mirrors the solution about x0."""
    rho_l, u_l, p_l, rho_r, u_r, p_r = data
    x0, t = 0.3, 0.1
    rng = np.random.default_rng(7)
    x = x0 + rng.uniform(-1.0, 1.0, 2000)
    r1, v1, p1, e1 = exact_riemann(x, t, *data, GAMMA, x0=x0)
    r2, v2, p2, e2 = exact_riemann(2 * x0 - x, t, rho_r, -u_r, p_r, rho_l, -u_l, p_l, GAMMA, x0=x0)
    np.testing.assert_allclose(r2, r1, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(v2, -v1, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(p2, p1, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(e2, e1, rtol=1e-12, atol=1e-14)


def test_generated_vacuum() -> None:
    """Two strong rarefactions: vacuum in the middle, no NaN, fans ending at the fronts."""
    data = (1.0, -5.0, 0.4, 1.0, 5.0, 0.4)
    c = np.sqrt(GAMMA * 0.4)
    assert 2 * (c + c) / (GAMMA - 1.0) < 10.0  # Toro eq. 4.40 violated
    with pytest.raises(ValueError, match="vacuum"):
        star_state(*data, GAMMA)
    t = 0.2
    x = np.linspace(-3.0, 3.0, 60_001)
    with np.errstate(all="raise", under="ignore"):
        rho, vel, p, e = exact_riemann(x, t, *data, GAMMA)
    for arr in (rho, vel, p, e):
        assert np.all(np.isfinite(arr))
    s_front = -5.0 + 2.0 * c / (GAMMA - 1.0)  # left vacuum front, Toro section 4.6.3
    vac = np.abs(x) < abs(s_front) * t * (1 - 1e-9)
    assert np.all(rho[vac] == 0.0) and np.all(p[vac] == 0.0) and np.all(e[vac] == 0.0)
    np.testing.assert_allclose(vel[vac], x[vac] / t)  # documented convention
    assert np.all(rho[~vac] > 0.0)
    # density goes continuously to zero at the fronts; p rho^-gamma is uniform in the fans
    near = np.abs(np.abs(x) - abs(s_front) * t) < 1e-3
    assert rho[near].max() < 1e-4
    fan = ~vac & (np.abs(x) < (5.0 + c) * t)
    np.testing.assert_allclose(p[fan] / rho[fan] ** GAMMA, 0.4, rtol=1e-9)


def test_near_vacuum_star_state_is_positive() -> None:
    """Just below the vacuum threshold p* is tiny but positive and finite."""
    c = np.sqrt(GAMMA * 0.4)
    du = 4.0 * c / (GAMMA - 1.0) * (1.0 - 1e-6)
    p_star, u_star = star_state(1.0, -du / 2, 0.4, 1.0, du / 2, 0.4, GAMMA)
    assert 0.0 < p_star < 1e-20
    assert u_star == pytest.approx(0.0, abs=1e-12)
    rho, vel, p, e = exact_riemann(
        np.linspace(-1, 1, 1001), 0.1, 1.0, -du / 2, 0.4, 1.0, du / 2, 0.4, GAMMA
    )
    assert np.all(np.isfinite(rho) & np.isfinite(vel) & np.isfinite(p) & np.isfinite(e))


def test_initial_vacuum_right() -> None:
    """Gas expanding into vacuum: a single rarefaction with front at u_L + 2 c_L/(gamma-1)."""
    t = 0.1
    c = np.sqrt(GAMMA)
    front = 2.0 * c / (GAMMA - 1.0)
    x = np.array([-c * t * 1.01, -0.5 * c * t, 0.0, 0.99 * front * t, 1.01 * front * t])
    rho, vel, p, _ = exact_riemann(x, t, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, GAMMA)
    assert rho[0] == 1.0 and p[0] == 1.0 and vel[0] == 0.0
    assert np.all(rho[1:4] > 0.0) and np.all(np.diff(rho[:4]) < 0.0)
    assert rho[4] == 0.0 and p[4] == 0.0 and vel[4] == pytest.approx(x[4] / t)
    # Riemann invariant u + 2c/(gamma-1) is constant through the fan (Toro eq. 4.56)
    c_fan = np.sqrt(GAMMA * p[1:4] / rho[1:4])
    np.testing.assert_allclose(vel[1:4] + 2.0 * c_fan / (GAMMA - 1.0), front, rtol=1e-12)
    with pytest.raises(ValueError):
        star_state(1.0, 0.0, 1.0, 0.0, 0.0, 0.0, GAMMA)


def test_invalid_input() -> None:
    with pytest.raises(ValueError):
        star_state(1.0, 0.0, -1.0, 1.0, 0.0, 1.0, GAMMA)
    with pytest.raises(ValueError):
        star_state(1.0, 0.0, 1.0, 1.0, 0.0, 1.0, 1.0)
    with pytest.raises(ValueError):
        exact_riemann(np.zeros(3), 0.0, *SOD, GAMMA)
