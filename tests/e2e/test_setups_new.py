"""The setups of the verification problems: soundwave, gresho, noh, kh (and the Sod L1 window)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lucy.analytic import gresho_pressure, gresho_vphi, sound_wave
from lucy.config import HydroConfig, load_config
from lucy.run.simulation import Simulation
from lucy.setups import SETUPS, gresho, kh, noh, sod, soundwave

HYDRO = HydroConfig(gamma=5.0 / 3.0)


def test_registered():
    for name in ("gresho", "kh", "noh", "soundwave"):
        assert name in SETUPS
        cfg = load_config(name)  # the example config of each loads and validates
        assert cfg.initial_conditions.setup == name


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_soundwave_carries_the_density_perturbation(dim):
    p = soundwave.Params(dim=dim, n=32, amplitude=1e-3)
    part, box = soundwave.build(p, HYDRO)
    assert np.allclose(part.m, part.m[0])  # equal masses
    assert box.periodic[:dim].all()
    x = np.sort(part.x[:, 0])
    k = 2 * math.pi
    # the mass coordinate q = x + (A/k)(1 - cos kx) of the particles is the unperturbed lattice
    q = x + p.amplitude / k * (1.0 - np.cos(k * x))
    rows = len(x) // p.n
    lattice = np.repeat((np.arange(p.n) + 0.5) / p.n, rows)
    assert np.allclose(np.sort(q), lattice, atol=1e-12)
    rho, v, _ = sound_wave(part.x[:, 0], 0.0, amplitude=p.amplitude, cs=1.0)
    assert np.allclose(part.v[:, 0], v, rtol=0, atol=1e-15)  # cs = sqrt(5/3 0.6) = 1
    # isentropic: P = P0 (rho/rho0)^gamma
    P = (HYDRO.gamma - 1) * rho * part.u
    assert np.allclose(P, 0.6 * rho**HYDRO.gamma, rtol=1e-12)


def test_soundwave_l1_is_zero_for_the_exact_state():
    p = soundwave.Params(dim=1, n=64)
    part, _ = soundwave.build(p, HYDRO)
    rho, _, _ = sound_wave(part.x[:, 0], 0.0, amplitude=p.amplitude, cs=1.0)
    e = soundwave.l1_errors(part.x, part.v, rho + 3e-3, 0.0, p, HYDRO)  # constant bias ignored
    assert e["v"] < 1e-12 and e["rho"] < 1e-9


def test_gresho_is_the_steady_vortex():
    p = gresho.Params(n=32)
    part, box = gresho.build(p, HYDRO)
    assert abs(part.n - 32**2) / 32**2 < 0.05  # N ~ n^2
    r, vphi = gresho.vphi_of(part.x, part.v)
    assert np.allclose(vphi, gresho_vphi(r), atol=1e-14)
    P = (HYDRO.gamma - 1) * 1.0 * part.u
    assert np.allclose(P, gresho_pressure(r), rtol=1e-14)
    assert gresho.l1_vphi(part.x, part.v) < 1e-14
    # radial velocity is zero
    dx = part.x[:, :2] - 0.5
    assert np.abs(np.einsum("ij,ij->i", part.v[:, :2], dx)).max() < 1e-14


@pytest.mark.parametrize("dim", [2, 3])
def test_noh_is_a_cold_converging_ball(dim):
    p = noh.Params(dim=dim, n=16 if dim == 3 else 32)
    part, box = noh.build(p, HYDRO)
    r = np.linalg.norm(part.x[:, :dim], axis=1)
    assert r.max() < p.radius
    assert not box.periodic.any()
    vr = np.einsum("ij,ij->i", part.v[:, :dim], part.x[:, :dim]) / r
    assert np.allclose(vr, -p.v0)  # purely radial inflow at v0
    assert np.allclose(np.linalg.norm(part.v, axis=1), p.v0)
    # the mass is rho0 times the volume of the ball, to the lattice's surface roughness
    vol = math.pi * p.radius**2 if dim == 2 else 4 / 3 * math.pi * p.radius**3
    assert abs(part.m.sum() / (p.rho0 * vol) - 1) < 0.03
    assert np.allclose((HYDRO.gamma - 1) * p.rho0 * part.u, p.P0)


def test_noh_measure_on_the_exact_profile():
    """The diagnostics read the exact answer off an exact (binned) state."""
    from lucy.analytic import noh_profile

    p = noh.Params(dim=2)
    rng = np.random.default_rng(1)
    x = np.zeros((40000, 3))
    x[:, :2] = rng.uniform(-0.4, 0.4, (40000, 2))
    r = np.linalg.norm(x[:, :2], axis=1)
    rho, _, _ = noh_profile(r, 0.6, 5 / 3, 2)
    m = noh.measure(x, np.zeros_like(x), rho, np.ones(len(r)), 0.6, p, 5 / 3)
    assert m["rho_post"] == pytest.approx(16.0)
    assert m["wall_dip"] == pytest.approx(1.0)
    assert m["l1_rho"] < 1e-12


def test_kh_particles_follow_the_density_profile():
    p = kh.Params(n=64)
    part, box = kh.build(p, HYDRO)
    assert np.allclose(part.m, part.m[0])
    assert part.m.sum() == pytest.approx(1.5, rel=1e-12)  # int rho dy = 1.5
    # the mass below y follows M(y) = int_0^y rho dy' to within one row of particles
    y = np.sort(part.x[:, 1])
    below = (np.arange(len(y)) + 0.5) * part.m[0]
    yy = np.linspace(0, 1, 200001)
    rr = kh.density(yy, p)
    cum = np.concatenate([[0.0], np.cumsum(0.5 * (rr[1:] + rr[:-1]) * np.diff(yy))])
    _, counts, _ = kh._rows(p)
    assert np.max(np.abs(below - np.interp(y, yy, cum))) < counts.max() * part.m[0]
    # the local lattice is nearly isotropic: row spacing ~ (sqrt(3)/2) x spacing along the row
    ys, counts, _ = kh._rows(p)
    ratio = np.diff(ys) * counts[:-1]
    assert np.all(np.abs(ratio / (math.sqrt(3) / 2) - 1) < 0.1)
    # velocities of McNally et al. (2012) and the seeded mode amplitude
    assert np.allclose(part.v[:, 0], kh.profile(part.x[:, 1], 0.5, -0.5, 0.025))
    M0 = kh.mode_amplitude(part.x, part.v[:, 1], part.h**2)
    assert M0 == pytest.approx(0.01, rel=0.02)
    assert np.allclose((HYDRO.gamma - 1) * kh.density(part.x[:, 1], p) * part.u, 2.5)


def test_kh_profile_is_continuous():
    y = np.array([0.25 - 1e-12, 0.25 + 1e-12, 0.5 - 1e-12, 0.5 + 1e-12, 0.75 - 1e-12, 0.75 + 1e-12])
    r = kh.profile(y, 1.0, 2.0, 0.025)
    assert np.allclose(r[0::2], r[1::2], atol=1e-9)


def test_sod_window_keeps_the_default():
    p = sod.Params(n=100)
    part, _ = sod.build(p, HydroConfig(gamma=1.4))
    rho = np.where(part.x[:, 0] < 1.0, 1.0, 0.125)
    P = np.where(part.x[:, 0] < 1.0, 1.0, 0.1)
    e0 = sod.l1_errors(part.x, part.v, rho, P, P / (0.4 * rho), 0.01, p, 1.4)
    e1 = sod.l1_errors(part.x, part.v, rho, P, P / (0.4 * rho), 0.01, p, 1.4, window=0.5)
    assert e0 == e1  # tube 1 is the window of half-width L/2 = 0.5
    e2 = sod.l1_errors(part.x, part.v, rho, P, P / (0.4 * rho), 0.01, p, 1.4, window=0.1)
    assert e2["rho"] > e0["rho"]  # a narrower window sees the same error over fewer particles


@pytest.mark.slow
@pytest.mark.parametrize("name", ["soundwave", "gresho", "noh", "kh"])
def test_examples_run_and_analyse(name, tmp_path):
    over = {
        "soundwave": ["time.t_end=0.05"],
        "gresho": ["initial_conditions.n=24", "time.t_end=0.01"],
        "noh": ["initial_conditions.n=16", "time.t_end=0.01"],
        "kh": ["initial_conditions.n=24", "time.t_end=0.01"],
    }[name]
    sim = Simulation.from_config(name, overrides=over + ["output.dt=0.01"], outdir=tmp_path)
    sim.run(progress=False, quiet=True)
    res = SETUPS[name].analyse(sim, tmp_path)
    assert (tmp_path / f"{name}.png").is_file()
    assert res
