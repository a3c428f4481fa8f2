"""The wave tank (issue 33, item 1): the dispersion relation, the wavemaker transfer functions
(Biesel; Dean & Dalrymple 1991, eqs. 6.20, 6.23), the paddle's rows on their prescribed path
through the symplectic step, the damping zone's reduction, the two-gauge separation (Goda &
Suzuki 1976), bad input (exit 2), and a short tank whose first crest travels at the linear
phase speed."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lucy.analysis.waves import (
    evanescent_wavenumbers,
    harmonic,
    piston_response,
    piston_transfer,
    two_gauge,
    zero_crossings,
)
from lucy.config import load_config
from lucy.errors import InputError
from lucy.physics.water import wavemaker as wmk
from lucy.physics.water.spec import WavemakerConfig
from lucy.run.simulation import Simulation

G = 9.81


@pytest.mark.parametrize("kh", [0.05, 0.4, 1.0, 1.53, 3.0, 12.0])
def test_dispersion_solver_recovers_kh(kh):
    h = 0.5
    k = kh / h
    period = 2.0 * math.pi / math.sqrt(G * k * math.tanh(kh))
    assert wmk.wavenumber(period, h, G) * h == pytest.approx(kh, rel=1e-12)


def test_dispersion_of_the_tank_wave():
    # h = 0.5 m, T = 1.2 s: L = 2.05 m, kh = 1.53 (the task's figures)
    k = wmk.wavenumber(1.2, 0.5, G)
    assert 2.0 * math.pi / k == pytest.approx(2.05, abs=0.005)
    assert k * 0.5 == pytest.approx(1.53, abs=0.005)
    c, cg = wmk.group_speed(1.2, 0.5, G)
    assert c == pytest.approx(2.0 * math.pi / k / 1.2, rel=1e-14)
    assert 0.5 * c < cg < c


def test_transfer_functions_deep_and_shallow_limits():
    for kh in (1e-4, 1e-3):
        assert wmk.piston_ratio(kh) / kh == pytest.approx(1.0, rel=1e-5)
        assert wmk.flap_ratio(kh) / (kh / 2.0) == pytest.approx(1.0, rel=1e-5)
    for kh in (20.0, 400.0):
        assert wmk.piston_ratio(kh) == pytest.approx(2.0, rel=1e-12)
    # (the flap: 2 - 2/kh deep)
    assert wmk.flap_ratio(50.0) == pytest.approx(2.0 - 2.0 / 50.0, rel=1e-12)
    assert wmk.flap_ratio(1e4) == pytest.approx(2.0, rel=2e-4)
    # in between, the piston moves more water than the flap: larger H/S
    for kh in (0.3, 1.0, 3.0):
        assert wmk.piston_ratio(kh) > wmk.flap_ratio(kh)


def _tank_cfg(dp=0.05, t_end=0.2, **wm):
    wave = {"depth": 0.5, "waveheight": 0.05, "waveperiod": 1.2, "ramp": 0.5, **wm}
    return load_config(
        {
            "initial_conditions": {"setup": "wavetank", "dp": dp, "length": 2.0},
            "wavemaker": wave,
            "water": {"enabled": True, "coefsound": 10.0, "visco": 0.01},
            "external": {"gravity": [0.0, -G, 0.0]},
            "time": {"t_end": t_end},
            "output": {"dir": "/tmp/lucy-test-wavemaker", "dt": 0.0},
        }
    )


@pytest.mark.parametrize(
    "wm", [{"type": "piston"}, {"type": "piston", "waveorder": 2}, {"type": "flap"}]
)
def test_paddle_rows_follow_the_prescribed_motion(wm):
    sim = Simulation(*_build(_tank_cfg(**wm)))
    (paddle,) = [m for m in sim.motions if isinstance(m, wmk.Wavemaker)]
    assert len(paddle.ids) > 0
    # (the half step: the rows as the second rate evaluation sees them)
    seen = []
    inner = sim.compute_derivatives

    def spy(t_eval=None, **kw):
        p = sim.particles
        rows = paddle.rows(sim)
        seen.append((t_eval, p.x[rows].copy(), p.v[rows].copy()))
        inner(t_eval, **kw)

    sim.compute_derivatives = spy
    sim.initialise()
    for step in range(60):
        if step == 30:
            sim.rebuild_neighbours()  # (a re-sort: the rows are found again by their ids)
            assert np.any(sim.particles.ids[1:] < sim.particles.ids[:-1])
        sim.step(sim.timestep())
        p = sim.particles
        rows = paddle.rows(sim)
        assert np.all(p.ids[rows] == paddle.ids)
        x, v = paddle.positions(sim.time)
        np.testing.assert_allclose(p.x[rows], x, rtol=0, atol=1e-15)
        np.testing.assert_allclose(p.v[rows], v, rtol=0, atol=1e-15)
    half = [s for s in seen if s[0] is not None and s[0] > 0.0]
    assert half
    for t, x_seen, v_seen in half[1::2]:  # (every other call: the half steps)
        x, v = paddle.positions(t)
        np.testing.assert_allclose(x_seen, x, rtol=0, atol=1e-15)
        np.testing.assert_allclose(v_seen, v, rtol=0, atol=1e-15)
    # the paddle moved: the ramped stroke at the run's end
    X, dX = paddle.displacement(sim.time)
    r, wt = sim.time / paddle.t_ramp, paddle.omega * sim.time
    want = r * (0.5 * paddle.stroke * math.sin(wt) + paddle.s2 * math.sin(2 * wt))
    assert X == pytest.approx(want, rel=1e-12)
    assert abs(X) > 0.0
    if wm.get("type") == "flap":
        # a rigid turn about the hinge: every row keeps its distance from it
        d0 = np.linalg.norm(paddle.x_rest - paddle.hinge, axis=1)
        d1 = np.linalg.norm(sim.particles.x[paddle.rows(sim)] - paddle.hinge, axis=1)
        np.testing.assert_allclose(d1, d0, rtol=1e-13)
        # v = dtheta/dt x r: perpendicular to r
        rr = sim.particles.x[paddle.rows(sim)] - paddle.hinge
        vv = sim.particles.v[paddle.rows(sim)]
        np.testing.assert_allclose(np.sum(rr * vv, axis=1), 0.0, atol=1e-15)


def _build(cfg):
    from lucy.run.simulation import make_initial_state

    particles, box, _ = make_initial_state(cfg)
    return particles, box, cfg


def test_displacement_velocity_is_its_derivative():
    cfg = _tank_cfg(waveorder=2)
    sim = Simulation(*_build(cfg))
    (paddle,) = sim.motions
    eps = 1e-6
    for t in (0.1, 0.3, 0.59, 0.61, 1.7):  # (the ramp ends at 0.6 s)
        num = (paddle.displacement(t + eps)[0] - paddle.displacement(t - eps)[0]) / (2 * eps)
        assert paddle.displacement(t)[1] == pytest.approx(num, rel=1e-6, abs=1e-9)
    # the stroke of Biesel's ratio; Madsen's term of its formula
    kh = paddle.k * 0.5
    assert paddle.stroke == pytest.approx(0.05 / wmk.piston_ratio(kh), rel=1e-14)
    assert paddle.s2 == pytest.approx(
        0.05**2 / (32 * 0.5) * (3 * math.cosh(kh) / math.sinh(kh) ** 3 - 2 / wmk.piston_ratio(kh)),
        rel=1e-14,
    )


def test_damping_reduces_velocity_by_the_stated_factor():
    n = 9
    x = np.zeros((n, 3))
    x[:, 0] = np.linspace(0.0, 4.0, n)  # limitmin 1, limitmax 3: s = 0 .. 1
    v = np.ones((n, 3)) * np.array([0.3, -0.2, 0.1])
    v0 = v.copy()
    ptype = np.zeros(n, dtype=np.int8)
    ptype[-1] = 2  # (a wall row: left alone)
    dt, red = 1e-3, 10.0
    wmk.damp(x, v, ptype, 1.0, 3.0, red, dt)
    s = np.clip((x[:, 0] - 1.0) / 2.0, 0.0, 1.0)
    f = 1.0 - dt * red * s**2
    f[-1] = 1.0
    np.testing.assert_allclose(v, v0 * f[:, None], rtol=1e-15)
    assert np.all(v[x[:, 0] <= 1.0] == v0[x[:, 0] <= 1.0])


def test_two_gauge_separates_incident_and_reflected_waves():
    omega, k, dx = 2 * math.pi / 1.2, 3.06, 0.5
    t = np.linspace(0.0, 12.0, 3001)
    a_i, a_r, phi = 0.025, 0.0031, 0.7
    x1 = 3.6

    def eta(x):
        return a_i * np.cos(omega * t - k * x) + a_r * np.cos(omega * t + k * x + phi) + 0.002

    z1 = harmonic(t, eta(x1), omega)
    z2 = harmonic(t, eta(x1 + dx), omega)
    got_i, got_r = two_gauge(z1, z2, k, dx)
    assert got_i == pytest.approx(a_i, rel=1e-4)
    assert got_r == pytest.approx(a_r, rel=1e-3)
    T, H, n = zero_crossings(t, a_i * np.sin(omega * t))
    assert T == pytest.approx(1.2, rel=1e-4) and H == pytest.approx(2 * a_i, rel=1e-3)
    assert n == 9


@pytest.mark.parametrize(
    "section,key,value",
    [
        ("wavemaker", "waveorder", 3),
        ("wavemaker", "type", "plunger"),
        ("wavemaker", "waveheight", -0.05),
        ("wavemaker", "waveheight", 0.5),  # (breaks: above the Miche limit)
        ("wavemaker", "depth", 0.0),
        ("wavemaker", "ramp", -1.0),
        ("wavemaker", "stroke", 0.1),
        ("damping", "limitmax", 0.5),
        ("damping", "redumax", 0.0),
    ],
)
def test_bad_wave_config_is_one_line_exit_2(section, key, value):
    raw = {
        "initial_conditions": {"setup": "wavetank"},
        "wavemaker": {"depth": 0.5, "waveheight": 0.05, "waveperiod": 1.2},
        "damping": {"limitmin": 1.0, "limitmax": 2.0},
        "water": {"enabled": True},
        "external": {"gravity": [0.0, -G, 0.0]},
    }
    raw[section][key] = value
    with pytest.raises(InputError) as exc:
        load_config(raw)
    assert exc.value.exit_code == 2
    assert f"[{section}]" in str(exc.value) and "\n" not in str(exc.value)


def test_flap_second_order_refused():
    with pytest.raises(InputError, match="waveorder"):
        load_config({"initial_conditions": {"setup": "wavetank"},
                     "wavemaker": {"type": "flap", "waveorder": 2, "depth": 0.5,
                                   "waveheight": 0.05, "waveperiod": 1.2},
                     "water": {"enabled": True}})  # fmt: skip


def test_paddle_needs_a_marked_wall_box():
    cfg = load_config(
        {
            "initial_conditions": {"setup": "boxes"},
            "geometry": {
                "dim": 2,
                "dp": 0.05,
                "fluid": [{"point": [0, 0, 0], "size": [1.0, 0.5, 0]}],
                "wall": [{"point": [0, 0, 0], "size": [1.0, 0.8, 0]}],
            },
            "wavemaker": {"depth": 0.5, "waveheight": 0.05, "waveperiod": 1.2},
            "water": {"enabled": True},
            "external": {"gravity": [0.0, -G, 0.0]},
            "time": {"t_end": 1.0},
        }
    )
    with pytest.raises(InputError, match="motion"):
        Simulation(*_build(cfg))


def _first_crest(t, eta, threshold):
    """The time of the first local maximum of eta above ``threshold`` (a parabola through
    the three samples about it)."""
    for j in range(1, len(eta) - 1):
        if eta[j] > threshold and eta[j] >= eta[j - 1] and eta[j] > eta[j + 1]:
            a, b, c = eta[j - 1], eta[j], eta[j + 1]
            off = 0.5 * (a - c) / (a - 2 * b + c)
            return t[j] + off * (t[j + 1] - t[j])
    return math.nan


def test_first_crest_travels_at_the_linear_wave_speed(tmp_path):
    # shallow water, kh = 0.47 (c_g = 0.94 c), H/h = 0.15; the first crest above H/4 timed at
    # two height gauges 0.8 m apart, the run ended before the end wall's echo (measured:
    # 1.39 m/s, c = 1.35 m/s, c_g = 1.27 m/s; ~8 CPU s)
    h, period, height, x1, x2 = 0.2, 2.0, 0.03, 0.6, 1.4
    gauge = {"type": "height", "every": 4}
    cfg = load_config(
        {
            "initial_conditions": {"setup": "wavetank", "dp": 0.02, "length": 2.4},
            "wavemaker": {"depth": h, "waveheight": height, "waveperiod": period, "ramp": 0.25},
            "water": {"enabled": True, "coefsound": 10.0, "visco": 0.01},
            "external": {"gravity": [0.0, -G, 0.0]},
            "time": {"t_end": 1.9},
            "output": {
                "dir": str(tmp_path),
                "dt": 0.0,
                "gauge": [
                    {**gauge, "name": "g1", "point": [x1, 0.1, 0.0], "point1": [x1, 0.3, 0.0]},
                    {**gauge, "name": "g2", "point": [x2, 0.1, 0.0], "point1": [x2, 0.3, 0.0]},
                ],
            },
        }
    )
    sim = Simulation(*_build(cfg), outdir=tmp_path)
    sim.run(quiet=True)
    d = np.genfromtxt(tmp_path / "gauges.csv", delimiter=",", names=True)
    eta1 = d["g1"] - (h - 0.1)
    eta2 = d["g2"] - (h - 0.1)
    t1 = _first_crest(d["time"], eta1, 0.25 * height)
    t2 = _first_crest(d["time"], eta2, 0.25 * height)
    c, cg = wmk.group_speed(period, h, G)
    speed = (x2 - x1) / (t2 - t1)
    assert speed == pytest.approx(c, rel=0.1)
    assert speed > 0.9 * cg


@pytest.mark.parametrize("period", [0.8, 1.2, 3.0])
def test_evanescent_wavenumbers_solve_their_dispersion_relation(period):
    h = 0.5
    omega = 2.0 * math.pi / period
    kn = evanescent_wavenumbers(omega, h, 20, G)
    assert np.allclose(kn * np.tan(kn * h), -(omega**2) / G, rtol=1e-9, atol=1e-9)
    n = np.arange(1, 21)
    assert np.all((kn * h > (n - 0.5) * math.pi) & (kn * h < n * math.pi))


def test_piston_transfer_far_field_is_biesel_and_the_flux_at_the_face_is_the_pistons():
    # the tank's wave: kh = 1.53, H/S = 1.415
    h, period = 0.5, 1.2
    omega = 2.0 * math.pi / period
    kh = wmk.wavenumber(period, h, G) * h
    eta, q = piston_transfer(omega, h, np.array([0.0, 0.3, 3.0 * h, 10.0]), modes=200, g=G)
    # far off only the progressive mode: |eta| / X = H/S (Dean & Dalrymple eq. 6.20)
    assert abs(eta[-1]) == pytest.approx(wmk.piston_ratio(kh), rel=1e-9)
    assert abs(eta[2]) == pytest.approx(wmk.piston_ratio(kh), rel=1e-3)  # (3h: e^(-k_1 3h))
    # at the face the modes carry the piston's volume flux h dX/dt = i omega h X
    assert q[0] == pytest.approx(1j * omega * h, rel=1e-4)
    # and continuity d eta/dt = -dq/dx between the points (a centred difference)
    x = np.array([0.29, 0.31])
    _, qq = piston_transfer(omega, h, x, modes=200, g=G)
    assert 1j * omega * eta[1] == pytest.approx(-(qq[1] - qq[0]) / 0.02, rel=1e-3)


def test_piston_response_of_the_ramped_stroke():
    """Linear theory in time: nothing ahead of the front, Biesel's height behind it."""
    spec = WavemakerConfig(enabled=True, depth=0.5, waveheight=0.05, waveperiod=1.2, ramp=2.0)
    paddle = wmk.Wavemaker(spec, np.arange(1), np.zeros((1, 3)), G)
    t = np.arange(0.0, 16.0, 0.006)
    X = np.array([paddle.displacement(s)[0] for s in t])
    x = np.array([2.05, 4.1])
    eta, q = piston_response(t, X, 0.5, x, g=G)
    _, cg = wmk.group_speed(1.2, 0.5, G)
    omega = 2.0 * math.pi / 1.2
    for i, xi in enumerate(x):
        ahead = t < 0.4 * xi / cg  # (well ahead of the group: the fastest, long waves are few)
        assert np.abs(eta[i, ahead]).max() < 0.02 * 0.025
        late = (t > 2.4 + xi / cg + 4.0) & (t < 14.0)
        h_steady = 2.0 * abs(harmonic(t[late], eta[i, late], omega))
        assert h_steady == pytest.approx(0.05, rel=5e-3)
        # a progressive wave's flux q = c eta (linear theory)
        c = omega / wmk.wavenumber(1.2, 0.5, G)
        assert 2.0 * abs(harmonic(t[late], q[i, late], omega)) == pytest.approx(
            c * h_steady, rel=5e-3
        )
