"""Global second-order Runge-Kutta (midpoint) steps."""

from __future__ import annotations

from lucy.integrate.leapfrog import evolved_scalars, predict_h


class RK2:
    """Midpoint RK2 with a global step (two rate evaluations a step)."""

    name = "rk2"

    def step(self, sim, dt: float) -> None:
        p = sim.particles
        names = [("x", "v"), ("v", "a")] + evolved_scalars(sim)
        for s, _ in names:
            sim.aux["y0_" + s] = getattr(p, s).copy()
        for s, ds in names:  # midpoint
            getattr(p, s)[:] = sim.aux["y0_" + s] + 0.5 * dt * getattr(p, ds)
        sim.box.wrap(p.x)
        predict_h(sim, 0.5 * dt)
        sim.compute_derivatives(sim.time + 0.5 * dt)
        for s, ds in names:  # full step with midpoint rates
            getattr(p, s)[:] = sim.aux["y0_" + s] + dt * getattr(p, ds)
        sim.box.wrap(p.x)
        predict_h(sim, 0.5 * dt)
        for s, _ in names:
            del sim.aux["y0_" + s]
        sim.compute_derivatives(sim.time + dt)
        sim.time += dt
        sim.particle_updates += 2 * sim.particles.n
