"""The force-module protocol: a module's rates are added, its timestep limit and energy
taken, its state checkpointed."""

from __future__ import annotations

import numpy as np
import pytest

from lucy.physics.modules import ForceModule
from lucy.run.simulation import Simulation


class Push(ForceModule):
    """A constant acceleration g along x, with a counter in its checkpointed state."""

    name = "push"

    def __init__(self, g):
        self.g = g
        self.calls = np.zeros(1, dtype=np.int64)

    def add_rates(self, sim, rows):
        sim.particles.a[rows, 0] += self.g
        self.calls += 1

    def dt_limit(self, sim, rows, dt):
        dt[rows] = np.minimum(dt[rows], 1e-3)

    def energy(self, sim):
        p = sim.particles
        return {"e_pot": float(-self.g * np.sum(p.m * p.x[:, 0]))}

    def state(self):
        return {"calls": self.calls}

    def load_state(self, d):
        self.calls = np.array(d["calls"])


def _sim(tmp_path):
    over = ["initial_conditions.n=100", "time.t_end=0.01", f"output.dir={tmp_path}"]
    return Simulation.from_config("sod", overrides=over)


def test_a_module_adds_its_rates_limits_the_step_and_gives_energy(tmp_path):
    ref, sim = _sim(tmp_path / "a"), _sim(tmp_path / "b")
    push = Push(0.5)
    sim.field_modules.append(push)
    sim.modules.insert(0, push)  # (before hydro: whose rates must add to it, not replace it)
    ref.initialise()
    sim.initialise()
    # its acceleration adds to the hydro one, row by row
    assert np.allclose(sim.particles.a[:, 0] - ref.particles.a[:, 0], 0.5, rtol=0, atol=1e-12)
    assert np.array_equal(sim.particles.a[:, 1:], ref.particles.a[:, 1:])
    assert sim.timestep() == 1e-3 < ref.timestep()
    e = sim.energies()
    assert e["e_pot"] == pytest.approx(-0.5 * np.sum(sim.particles.m * sim.particles.x[:, 0]))
    assert e["e_total"] == pytest.approx(e["e_kin"] + e["e_therm"] + e["e_pot"])
    assert ref.energies()["e_pot"] == 0.0


def test_a_module_state_is_checkpointed(tmp_path):
    sim = _sim(tmp_path / "a")
    push = Push(0.5)
    sim.field_modules.append(push)
    sim.modules.append(push)
    sim.initialise()
    sim.step(sim.timestep())
    d = sim.state_dict()
    assert int(d["modules/push/calls"][0]) == push.calls[0] >= 2
    back = _sim(tmp_path / "b")
    again = Push(0.5)
    back.field_modules.append(again)
    back.modules.append(again)
    back.load_state_dict(d)
    assert again.calls[0] == push.calls[0]
    # a checkpoint with the state of a module this run does not have is refused
    with pytest.raises(KeyError, match="push"):
        _sim(tmp_path / "c").load_state_dict(d)
