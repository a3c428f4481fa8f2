"""Sedov-Taylor blasts: shock radius against R = xi0 (E t^2 / rho)^(1/5) and energy conservation
(core issue), with global and individual timesteps, and the timestep limiter (Saitoh & Makino
2009) that keeps a cold, inactive neighbourhood from being overrun by the blast."""

from __future__ import annotations

import pytest

from lucy.errors import HealthError
from lucy.run.simulation import Simulation
from lucy.setups import sedov
from lucy.verify.sedov import measure


def _run(dim, n, tmp_path, *overrides):
    sim = Simulation.from_config(
        "sedov",
        overrides=[
            f"initial_conditions.dim={dim}",
            f"initial_conditions.n={n}",
            "time.t_end=0.05",
            "output.dt=0.05",
            *overrides,
        ],
        outdir=tmp_path,
    )
    summary = sim.run(progress=False, quiet=True)
    p = sedov.Params(**sim.config.initial_conditions.params)
    return sim, summary, measure(sim, p, dim, sim.config.hydro.kernel)


@pytest.mark.parametrize("stepping", ["global", "individual"])
def test_sedov_3d(stepping, tmp_path):
    """3D, gamma = 5/3, E = 1, rho = 1, 32^3 particles, t = 0.05: the shock (the radius of the
    kernel-smoothed self-similar profile that fits the particles, and the Lagrangian radius of
    the shocked mass) within 3% of Sedov-Taylor; total energy to 1%."""
    sim, summary, m = _run(3, 32, tmp_path, f"time.stepping={stepping}")
    assert sim.particles.n > 30000
    assert abs(m["err_fit"]) < 0.03, m
    assert abs(m["err_mass"]) < 0.03, m
    assert abs(summary["energy_drift"]) < 0.01, summary["energy_drift"]
    assert sim.particles.u.min() > 0.0


def test_limiter_keeps_the_blast_from_breaking_in(tmp_path):
    """2D Sedov with individual timesteps. Without the limiter the cold gas ahead of the shock
    sleeps on its long timestep while the blast overruns it (the run fails); with it (and the
    wake-ups) the shock radius is right to 3% and energy is conserved to 1%."""
    sim, summary, m = _run(2, 64, tmp_path / "on", "time.stepping=individual")
    assert sim.n_woken > 0
    assert abs(m["err_fit"]) < 0.03, m
    assert abs(summary["energy_drift"]) < 0.01, summary["energy_drift"]
    broken = False
    try:
        _, summary_off, m_off = _run(
            2, 64, tmp_path / "off", "time.stepping=individual", "time.limiter_bins=0"
        )
        broken = abs(m_off["err_fit"]) > 0.03 or abs(summary_off["energy_drift"]) > 0.01
    except HealthError:
        broken = True
    assert broken


def test_block_steps_drift_only_what_an_event_reads(tmp_path, monkeypatch):
    """Block steps drift only the particles an event reads while a bound of the drifts keeps
    every list valid (``LAZY_DRIFT``): the same run as with every particle drifted at every
    event (the same steps and list builds; x, v, u, h, rho to round-off), with most events
    not drifting every particle."""
    import numpy as np

    from lucy.domain import neighbours as nb
    from lucy.integrate import blocks

    calls = []
    full = nb.drift_check_all

    def counted(*args):
        calls.append(1)
        return full(*args)

    monkeypatch.setattr(nb, "drift_check_all", counted)
    runs = {}
    for lazy in (False, True):
        monkeypatch.setattr(blocks, "LAZY_DRIFT", lazy)
        calls.clear()
        sim, _, _ = _run(3, 20, tmp_path / str(lazy), "time.stepping=individual")
        runs[lazy] = (sim, len(calls))
    (ref, n_ref), (lazy, n_lazy) = runs[False], runs[True]
    assert n_ref == ref.step_count and 2 * n_lazy < ref.step_count
    assert (lazy.step_count, lazy.n_rebuilds) == (ref.step_count, ref.n_rebuilds)
    assert not lazy._stale and np.all(lazy.aux["t_x"] == lazy._t_now)
    a, b = lazy.particles, ref.particles
    ia, ib = np.argsort(a.ids), np.argsort(b.ids)  # (the memory orders may differ)
    assert np.array_equal(a.ids[ia], b.ids[ib])
    for name in ("x", "v", "u", "h", "rho"):
        x, y = getattr(a, name)[ia], getattr(b, name)[ib]
        assert np.allclose(x, y, rtol=1e-9, atol=1e-12 * np.abs(y).max()), name
