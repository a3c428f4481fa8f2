"""Time-dependent viscosity switches: alpha rises in shocks and decays where the flow is smooth
(Morris & Monaghan 1997; Cullen & Dehnen 2010)."""

from __future__ import annotations

import numpy as np
import pytest

import lucy
from lucy.analytic import exact_riemann
from lucy.run.simulation import Simulation


@pytest.mark.parametrize(
    "switch,alpha_min",
    [("cullen-dehnen", 0.0), ("morris-monaghan", 0.1), ("cullen-dehnen+balsara", 0.0)],
)
def test_alpha_tracks_the_shock(switch, alpha_min, tmp_path):
    sim = Simulation.from_config(
        "sod",
        outdir=tmp_path,
        overrides=[
            f"viscosity.switch={switch}",
            f"viscosity.alpha_min={alpha_min}",
            "time.t_end=0.15",
            "output.dt=0.15",
        ],
    )
    sim.run(progress=False)
    p = sim.particles
    x = p.x[:, 0]
    # exact shock position of tube 1 at t = 0.15 (interface at x = 1)
    xs = np.linspace(1.0, 1.5, 5001)
    rho = exact_riemann(xs, sim.time, 1, 0, 1, 0.125, 0, 0.1, 1.4, x0=1.0)[0]
    x_shock = xs[np.flatnonzero(rho > 0.2)[-1]]
    near = np.abs(x - x_shock) < 0.03
    quiet = (x > 0.3) & (x < 0.6)  # undisturbed gas
    assert p.alpha[near].max() > 0.3
    assert p.alpha[quiet].max() < alpha_min + 0.02
    assert p.alpha.min() >= alpha_min - 1e-12 and p.alpha.max() <= 1.0 + 1e-12
    snap = lucy.load_snapshot(tmp_path / "snapshot_0001.hdf5")
    assert "Alpha" in snap.fields
    np.testing.assert_allclose(np.sort(snap.fields["Alpha"]), np.sort(p.alpha))


def test_bad_bounds(tmp_path):
    with pytest.raises(lucy.InputError, match="alpha_min"):
        Simulation.from_config("sod", overrides=["viscosity.alpha_min=2"], outdir=tmp_path)
