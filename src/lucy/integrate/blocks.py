"""Individual (block) timesteps: power-of-two bins below a root step; each event evaluates
the particles whose step ends and kicks them and their neighbours with the leapfrog weights of
each pair (Saitoh & Makino 2009 limiter and wake-ups; Durier & Dalla Vecchia 2012).

The pair-wise module (hydro) gives equal and opposite impulses pair by pair
(``forces.block_impulses``, ``scatter_impulses``): momentum conserved to round-off. Every other
module adds its rates to the acceleration of the active particles, which the same impulses kick
each particle with: the weight kappa_c = tick (t1_c - t0_c)/2 (closing half of the old step and
opening half of the new), as a global leapfrog step does. The thermal energy of each event
is made compatible with its kicks (``timestepping.compatible_energy``; Owen 2014): the
half-step energy less that of the pending opening half-kicks, E', is kept to round-off from
event to event (E' = E whenever every particle is synchronised, but for sum m (v - v*) . P).
"""

from __future__ import annotations

import numba
import numpy as np

from lucy.domain import neighbours as nb
from lucy.integrate import timestepping as ts
from lucy.physics import eos as eos_mod
from lucy.physics.hydro import forces as frc
from lucy.state.particles import mark_blocks

#: block steps: drift only the particles an event reads while a bound of the drifts keeps
#: every list valid (``BlockSteps.drift``)
LAZY_DRIFT = True


def wake_records(aux: dict, n: int) -> None:
    """Each particle's last wake-up: its tick (``t_wake``, -1: none) and the step end before it
    (``t1_prev``), which the pair weights read (``forces.wake_excess``); made when missing."""
    if "t_wake" not in aux:
        aux["t_wake"] = np.full(n, -1, dtype=np.int64)
        aux["t1_prev"] = aux["t1"].copy() if "t1" in aux else np.zeros(n, dtype=np.int64)


class BlockSteps:
    """The block-step integrator (its state lives on the Simulation: ``aux`` and the tick
    counters, which checkpoints save)."""

    name = "individual"

    def step(self, sim, dt: float) -> None:
        """Advance to the next block event (``dt``: the time to it, from ``sim.timestep()``)."""
        self.event(sim)
        sim.particle_updates += len(sim.active)

    def start(self, sim) -> None:
        """Set up block timesteps at t = 0 (all particles active) and give every particle the
        opening half of its first leapfrog step."""
        p = sim.particles
        n = p.n
        sim._kmax = 40
        sim._smax = np.int64(1) << np.int64(sim._kmax)
        sim._tick = sim.root_step() / float(sim._smax)
        sim._t_now = 0
        A = sim.aux
        A["t0"] = np.zeros(n, dtype=np.int64)
        A["t1"] = np.zeros(n, dtype=np.int64)
        A["t_x"] = np.zeros(n, dtype=np.int64)  # (the tick of each position)
        wake_records(A, n)
        A["is_active"] = np.ones(n, dtype=np.bool_)
        A["v_half"] = p.v.copy()
        A["u_half"] = p.u.copy()
        A.update(sim._event_scratch(n))
        A["v_sync0"] = p.v.copy()
        A["u_sync0"] = p.u.copy()
        A["rho_eval"] = p.rho.copy()
        A["h_eval"] = p.h.copy()
        A["divv_eval"] = p.divv.copy()
        A["ddivv_eval"] = np.zeros(n)
        if sim.field_modules:
            A["a_field"] = np.zeros((n, 3))  # the field modules' acceleration at each event
        sim.active = np.arange(n, dtype=np.int64)
        self.kicks(sim, sim.active, np.zeros(0, dtype=np.int64))

    def kicks(self, sim, active: np.ndarray, touched: np.ndarray) -> None:
        """New steps of the active particles (criteria, limiter, wake-ups), then the pair
        impulses of this event."""
        ph = sim.physics
        p = sim.particles
        A = sim.aux
        nl = sim.nlist
        t_now = sim._t_now
        wake_records(A, p.n)  # (a checkpoint of an older lucy has none)
        work = np.concatenate([active, touched])
        sim._work = work
        q = sim.hydro.pack(sim, work)
        # the pairs of each active particle (within either kernel, the inactive ones too: d's
        # lists are not needed), its rates and its signal maxima: one pass before the new
        # steps, which take these (the Courant and force criteria at t_now); the pairs'
        # weights need the steps: ``block_impulses`` below evaluates again only the pairs
        # whose weights are not their active particle's, and the inactive ones
        ub = np.zeros(len(active) + 1, dtype=np.int64)
        np.cumsum(nl.span[active, 1] - nl.span[active, 0], out=ub[1:])
        near = sim._buffer("near", int(ub[-1]), nb.INDEX)
        cross = sim._buffer("cross", int(ub[-1]), nb.INDEX)
        nn = np.empty(len(active), dtype=np.int64)
        cnt = np.empty(len(active), dtype=np.int64)
        # (every h within its list's radius: the lists are valid for the work rows)
        # the rates at t_now: zeroed, then each module adds its own (hydro: with the pair lists)
        ts.zero_rows(active, p.a, p.du)
        sim.hydro.pair_pass(sim, active, A["is_active"], q, ub, near, nn, cross, cnt)
        if sim.field_modules:
            a_pair = p.a[active]
            for mod in sim.field_modules:
                mod.add_rates(sim, active)
            # the field modules' acceleration at this event (for the wake-ups' correction)
            A["a_field"][active] = p.a[active] - a_pair
        ts.criteria(active, p.h, p.vsig, p.a, ph.courant, ph.c_force, A["dt_cand"])
        for mod in sim.modules:
            mod.dt_limit(sim, active, A["dt_cand"])
        lim = float(2**sim.config.time.limiter_bins) if sim.config.time.limiter_bins else 0.0
        # the neighbours' steps that the limiter compares, and their minimum: a floor that lets
        # most active particles skip the limiter's loop (0 makes every one run it, the same
        # steps)
        dt_nbr = sim._buffer("dt_nbr", p.n, np.float64)  # (read for the work rows only)
        floor = 0.0
        if lim > 0.0:
            floor = ts.limiter_steps(
                work, A["is_active"], A["dt_cand"], A["t0"], A["t1"], sim._tick, dt_nbr
            )
        ts.assign_steps(
            active,
            A["dt_cand"],
            dt_nbr,
            t_now,
            sim._tick,
            sim._smax,
            lim,
            ub,
            near.view(np.uint32),
            nn,
            A["new_len"],
            floor,
        )
        A["t1"][active] = t_now + A["new_len"][active]
        sim._t_next = None  # (and wake_up below)
        # the records of each active particle's inactive pairs, and room for one more
        rec_off = np.zeros(len(active) + 1, dtype=np.int64)
        np.cumsum(cnt + 1, out=rec_off[1:])
        if lim > 0.0 and len(touched):
            t1_was = A["t1"][touched] if sim.field_modules else None
            sim.n_woken += int(
                ts.wake_up(
                    touched,
                    active,
                    ub,
                    cross,
                    cnt,
                    A["new_len"],
                    A["t0"],
                    A["t1"],
                    t_now,
                    np.int64(lim),
                    numba.get_num_threads(),
                    A["t_wake"],
                    A["t1_prev"],
                )
            )
            if t1_was is not None:
                # a woken particle's step ends earlier than the opening half-kick of its field
                # acceleration assumed: take back the part beyond its new end, tick (t1_old -
                # t1_new)/2 a_field, so that each particle's field kicks add up to its time
                cut = t1_was - A["t1"][touched]
                woken = touched[cut > 0]
                if len(woken):
                    w = (0.5 * sim._tick) * cut[cut > 0].astype(np.float64)
                    A["v_half"][woken] -= w[:, None] * A["a_field"][woken]
                    if sim.sink_module is not None:  # (its sinks' part: their reaction)
                        sim.sink_module.block_wake(sim, woken, w)
        if sim.sink_module is not None:
            # the sinks' reaction to the active particles' impulses kappa_c a_c below
            sim.sink_module.block_kick(sim, active)
        rec = sim._buffer("rec", 4 * int(rec_off[-1]), np.float64).reshape(-1, 4)
        frc.block_impulses(
            active,
            A["is_active"],
            q,
            A["t0"],
            A["t1"],
            t_now,
            sim._tick,
            p.a,
            p.du,
            A["dv"],
            A["dv_open"],
            A["du_imp"],
            A["du_open"],
            A["t_wake"],
            A["t1_prev"],
            ub,
            near,
            nn,
            rec_off,
            rec,
            nl.period,
            *ph.force_params,
        )
        frc.scatter_impulses(
            touched,
            active,
            A["t0"],
            A["t1"],
            t_now,
            sim._tick,
            ub,
            cross,
            cnt,
            rec_off,
            rec,
            A["dv"],
            A["dv_open"],
            A["du_imp"],
            A["du_open"],
            A["t_wake"],
            A["t1_prev"],
            ph.evolve_u,
            numba.get_num_threads(),
        )
        if ph.evolve_u:
            if "p_open" not in A:  # (each particle's pending opening half-kicks: hydro part)
                A["p_open"] = np.zeros((p.n, 3))
                A["p_dot"] = np.zeros(p.n)
            ts.compatible_energy(
                work,
                A["is_active"],
                A["dv"],
                A["dv_open"],
                A["v_half"],
                p.v,
                A["a_field"] if sim.field_modules else np.zeros((0, 3)),
                A["t0"],
                A["t1"],
                t_now,
                sim._tick,
                A["u_half"],
                A["p_open"],
                A["p_dot"],
            )
        ts.apply_impulses(
            work,
            A["is_active"],
            A["dv"],
            A["du_imp"],
            A["dv_open"],
            A["du_open"],
            A["v_half"],
            A["u_half"],
            p.v,
            p.u,
            A["v_sync0"],
            A["u_sync0"],
            A["t0"],
            t_now,
        )

    def predict(self, sim, work: np.ndarray, elapsed: np.ndarray) -> None:
        """Predicted v, u and drifted rho, h of the particles in ``work`` at the current event."""
        p = sim.particles
        A = sim.aux
        ts.predict(
            work, A["v_sync0"], A["u_sync0"], p.a, p.du, A["t0"], sim._t_now, sim._tick, p.v, p.u
        )
        ts.drift_state(
            work,
            A["rho_eval"],
            A["h_eval"],
            A["divv_eval"],
            A["ddivv_eval"],
            elapsed,
            sim.physics.dim,
            p.rho,
            p.h,
        )

    def touched(self, sim) -> np.ndarray:
        """The inactive neighbours of the active particles (the lists of the active ones made,
        when lazy; the pair loops need no list of an inactive particle)."""
        act = sim.active
        sim._lists_of(act)
        nl = sim.nlist
        n = sim.particles.n
        flag = sim._buffers.get("touched_flag")
        if flag is None or len(flag) != n:
            flag = sim._buffers["touched_flag"] = np.zeros(n, dtype=np.int8)
        if 128 * len(act) > n:
            # many active: a parallel marking pass, then one scan of the flags (64^3 Sedov
            # events of ~3 700 active: 1.4 ms against 2.6 ms collected one by one)
            ts.mark_touched(act, nl.span, nl.idx, flag)
            touched = np.flatnonzero(flag > sim.aux["is_active"].view(np.int8)).astype(np.int64)
            flag.fill(0)
            return touched
        # few: collect them from the lists (no pass over every particle)
        out = sim._buffer("touched", n)
        m = ts.collect_touched(act, sim.aux["is_active"], nl.span, nl.idx, flag, out)
        return np.sort(out[:m])

    def drift(self, sim, t_next: int) -> None:
        """Drift the particles to tick ``t_next`` (x += (t_next - t_x) tick v_half). With lists
        of these particles: while a bound of every drift since the build (the largest speed
        times the time, ``_drift_bound``) leaves every list valid, none is drifted here (the
        event drifts those it reads, ``_drift_rows``); else every one is, every list checked
        in the same pass, and the drifts kept for this event (``_known_drifts``) when they are
        all valid. (64^3 Sedov: a pass over every particle at ~1 event in 5.)"""
        p = sim.particles
        A = sim.aux
        ph = sim.physics
        nl = sim.nlist
        sim._known_drifts = None
        tick = sim._tick
        if nl is None or nl.n != p.n:
            sim._sync_positions(t_next)
            return
        d = sim._buffer("drift", p.n, np.float64)
        b = sim._drift_bound
        rel = sim._relative
        none = np.zeros(0, dtype=np.int64)
        if LAZY_DRIFT and b is not None:
            if rel is not None:
                # held by the relative test: each |dx_a - dx_b| has grown by at most 2 max|v| t
                # since, and so its bound e_a (the near b too: ``nb.relative_excess``)
                grown = rel[0] + 2.0 * b[1] * (t_next - sim._t_now) * tick
                if grown <= rel[1]:
                    rel[0] = grown
                    sim._stale = True
                    sim._known_drifts = (nl, sim._rel_excess, grown, none)
                    return
            else:
                bound = b[0] + b[1] * (t_next - sim._t_now) * tick
                if 2.0 * bound <= b[2]:
                    # every |x_a - x0_a| <= bound: R_a - support h_a - d_a >= bound >= every d_b
                    b[0] = bound
                    sim._stale = True
                    sim._known_drifts = (nl, d, bound, none)
                    return
        box = sim.box
        dmax, margin, vmax, slack = nb.drift_check_all(
            p.x,
            A["v_half"],
            A["t_x"],
            np.int64(t_next),
            tick,
            box.lo,
            box.periodic_lengths,
            box.dim,
            nl.x0,
            nl.period,
            p.h,
            ph.support,
            nl.radius,
            d,
        )
        sim._stale = False
        sim._drift_bound = np.array([dmax, vmax, slack])
        sim._relative = sim._rel_excess = None
        if margin >= dmax:
            sim._known_drifts = (nl, d, dmax, none)
            return
        if nb.RELATIVE_LISTS:
            # (one buffer: the e of an earlier test is dropped above)
            e = sim._buffer("rel_excess", p.n, np.float64)
            least = nb.relative_excess(nl, p.x, p.h, ph.support, d, dmax, e, sim._buffers)
            if least >= 0.0:
                sim._relative = np.array([0.0, least])
                sim._rel_excess = e
                sim._known_drifts = (nl, e, 0.0, none)
                return
        # (invalid: the check of every row in ensure_neighbours, then the build)
        sim._known_drifts = (nl, d, dmax, np.arange(p.n, dtype=np.int64))

    def drift_rows(self, sim, rows: np.ndarray, d: np.ndarray) -> None:
        """Drift the particles ``rows`` to the current tick (the others may lag, see
        ``_drift_block``), their drifts since the build to ``d``."""
        if sim._stale:
            sim._drift_to(rows, sim._t_now, d)

    def event(self, sim) -> None:
        """Advance to the next block event: drift everyone, then density, forces and impulses
        for the particles whose step ends now and their neighbours."""
        ph = sim.physics
        p = sim.particles
        A = sim.aux
        t_next = np.int64(sim._next_event())
        sim._t_next = None  # (the steps change below)
        self.drift(sim, int(t_next))
        if sim.sink_module is not None:  # (sub-cycled to the event)
            sim.sink_module.block_drift(sim, float(t_next - sim._t_now) * sim._tick)
        sim._t_now = int(t_next)
        sim.time = float(t_next) * sim._tick
        m = ts.activate(A["t1"], t_next, A["is_active"], sim._buffer("active", p.n))
        sim.active = sim._buffers["active"][:m].copy()
        # may re-sort the particles (and aux, active); the positions stay as they are until the
        # next event, so the density pass takes these drifts (while the lists are the same)
        d, dmax = sim.ensure_neighbours()
        sim._known_drifts = None
        A = sim.aux
        # the state at t_now of the particles this event reads (the active ones and their
        # neighbours): predicted v and u, and density and h drifted from their last evaluation
        # (the first guess of h for the active ones)
        touched = self.touched(sim)
        rebuilds = sim.n_rebuilds
        work = np.concatenate([sim.active, touched])
        # (those this event reads; their drifts to the drift buffer, which is d unless the
        # relative test holds the lists)
        self.drift_rows(sim, work, sim._buffer("drift", p.n, np.float64))
        elapsed = sim._buffer("elapsed", p.n, np.float64)  # read for the rows of work only
        ts.elapsed_rows(work, A["t0"], t_next, sim._tick, elapsed)
        self.predict(sim, work, elapsed)
        # the density pass checks the lists of the particles whose h the prediction changed
        sim._known_drifts = (sim.nlist, d, dmax, work)
        try:
            sim.hydro.prepare(sim, elapsed)  # may re-sort the particles, when an h outgrew its list
        finally:
            sim._known_drifts = None
        A = sim.aux
        if sim.n_rebuilds != rebuilds:
            touched = self.touched(sim)
            elapsed = sim._buffer("elapsed", p.n, np.float64)
            ts.elapsed_rows(
                np.concatenate([sim.active, touched]), A["t0"], t_next, sim._tick, elapsed
            )
            self.predict(sim, touched, elapsed)
        act = sim.active
        # rho, h, div v and d(div v)/dt between this evaluation and the last (for the next
        # prediction)
        ts.record_evaluation(
            act,
            p.rho,
            p.h,
            p.divv,
            elapsed,
            A["rho_eval"],
            A["h_eval"],
            A["divv_eval"],
            A["ddivv_eval"],
        )
        # pressure of the inactive neighbours from their predicted u
        eos_mod.update(touched, p, ph)
        self.kicks(sim, act, touched)
        b = sim._drift_bound
        nl = sim.nlist
        if b is not None and nl is not None and nl.n == p.n:
            # the bound of the drifts to come: the speeds and h this event changed
            vmax, slack = nb.rows_speed_slack(sim._work, A["v_half"], p.h, ph.support, nl.radius)
            b[1] = max(b[1], vmax)
            b[2] = min(b[2], slack)
            if sim._relative is not None:
                least = nb.rows_least_margin(sim._work, p.h, ph.support, nl.radius, sim._rel_excess)
                sim._relative[1] = min(sim._relative[1], least)
        bt = sim._block_totals
        if bt is not None and bt.bound_to(p.m, p.v, p.u):
            mark_blocks(sim._work, bt.dirty)  # (the rows whose v, u this event changed)
