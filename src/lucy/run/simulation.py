"""Simulation: the state of a run (particles, box, neighbour lists, the integrator's arrays)
and the run loop; it wires the force modules (``lucy.physics``) to the integrator
(``lucy.integrate``).

One step (global leapfrog kick-drift-kick, Price et al. 2018, eqs. 68-71; RK2 midpoint; or a
block event of individual steps):
    neighbours (reused while valid) -> each module's prepare (hydro: density & h, EOS,
    switches) -> rates zeroed, each module adds its own -> kick/drift
with a global timestep dt = min over particles and modules of their criteria (hydro:
C_cour h_a / vsig_a, C_force sqrt(h_a / |a_a|)) that lands exactly on every output time.
"""

from __future__ import annotations

import dataclasses
import errno
import math
import os
import time as _time
import weakref
from pathlib import Path
from typing import Any

import numba
import numpy as np

from lucy.config import Config, config_from_dict, load_config, resolve_units
from lucy.domain import neighbours as nb
from lucy.domain.box import Box
from lucy.domain.comm import SerialComm
from lucy.errors import HealthError, InputError, Interrupted, OutputError
from lucy.integrate import timestepping as ts
from lucy.integrate.blocks import BlockSteps
from lucy.integrate.leapfrog import Leapfrog
from lucy.integrate.rk2 import RK2
from lucy.integrate.symplectic import Symplectic
from lucy.physics.external import External
from lucy.physics.gravity.module import Gravity
from lucy.physics.hydro import density as dens
from lucy.physics.hydro.module import Hydro
from lucy.physics.params import SWITCH_NONE, Physics
from lucy.physics.sinks.module import LOG_HEADER as SINK_LOG_HEADER
from lucy.physics.sinks.module import SinkParticles
from lucy.state import types
from lucy.state.particles import BlockTotals, Particles, permuted, row_stats, rows_stats
from lucy.state.sinks import Sinks

#: block steps: the particles are re-sorted at every this many lazy list builds (and at every
#: full one), their lists made in between in the cells' order as it is (``nb.lazy_lists``)
SORT_EVERY = 4
ENERGY_HEADER = ["time", "step", "dt", "e_kin", "e_therm", "e_pot", "e_total", "px", "py", "pz"]
#: the energies and momenta of ``Simulation.energies`` in energy.csv's order
ENERGY_KEYS = ("e_kin", "e_therm", "e_pot", "e_total", "px", "py", "pz")


class Simulation:
    """An SPH run.

    >>> sim = Simulation.from_config("sod")      # doctest: +SKIP
    >>> sim.run()                                 # doctest: +SKIP

    Attributes: ``particles`` (:class:`Particles`), ``box`` (:class:`Box`), ``config``
    (:class:`Config`), ``physics`` (:class:`Physics`), ``time``, ``step_count``,
    ``next_output`` (index into :meth:`output_times` of the next snapshot), ``units`` (cgs
    values of the code units from ``[units]``, or None).
    """

    #: attributes (besides the particles, ``aux``, ``nlist`` and ``box``) that make up the state
    #: of a run in :meth:`state_dict`: add the name of any new state a step reads here
    STATE_ATTRS: tuple[str, ...] = (
        "time",
        "step_count",
        "next_output",
        "n_rebuilds",
        "_t_eval",
        "_last_dt",
        "_initialised",
        "balsara",
        "active",
        "_flag",
        "_e0",
        # individual (block) timesteps
        "_t_now",
        "_tick",
        "_smax",
        "_kmax",
        "n_woken",
        "particle_updates",
        "_unsorted_builds",
        "_drift_bound",
        "_relative",
        "_rel_excess",
        "_stale",
    )
    #: particle arrays that may hold NaN/inf by design (skipped by the NaN check of
    #: :meth:`check_health`)
    HEALTH_EXEMPT: tuple[str, ...] = ()

    def __init__(
        self,
        particles: Particles,
        box: Box,
        config: Config,
        outdir: str | Path | None = None,
        sinks: Sinks | None = None,
    ) -> None:
        self.particles = particles
        self.sinks = sinks if sinks is not None else Sinks()  # point masses, apart from the rows
        self.box = box
        self.config = config
        self.physics = Physics.from_config(config, particles.dim)
        self.comm = SerialComm()  # every global reduction (lucy.domain.comm)
        # the force modules: hydro, then those that add a field per particle (``ForceModule``)
        self.hydro = Hydro()
        ext = External.from_config(config.external, particles.dim)
        grav = Gravity.from_config(config.gravity, self.physics, particles.dim)
        # sinks (``[sinks]``): their gravity, kicks and drifts (Leapfrog), creation and
        # accretion after each step (``step``)
        self.sink_module = SinkParticles.from_config(config, self.physics)
        if self.sink_module is not None:
            self.sink_module.gravity = grav
        self._sink_log = None  # sinks.csv, opened at the first event
        self._sink_log_from: int | None = None  # resumed: the checkpoint's step
        self.field_modules: list = [m for m in (ext, grav, self.sink_module) if m is not None]
        self.modules: list = [self.hydro, *self.field_modules]
        self.gauges = None  # water's [[output.gauge]] (lucy.io.gauges)
        # boundary rows moved by wavemakers or bodies (``lucy.physics.motion``; symplectic)
        self.motions: list = []
        if config.water.enabled:
            fresh = not np.any(particles.rho)  # (not a checkpoint's rows)
            self._use_water(config, particles, outdir)
            if config.geometry.body:  # floating bodies (lucy.physics.bodies.floating)
                from lucy.physics.bodies.floating import FloatingBodies

                self.hydro.wall_force = True
                water = self.hydro.params if fresh else None
                self.motions.append(FloatingBodies.from_config(config, particles, outdir, water))
        if config.water.enabled:
            self.integrator = Symplectic(rho_wall_min=config.water.rho0)
        elif config.time.stepping == "individual":
            self.integrator = BlockSteps()
        elif config.time.integrator == "rk2":
            self.integrator = RK2()
        else:
            self.integrator = Leapfrog()
        if grav is not None and box.dim != 3:
            raise InputError(
                "self-gravity needs a 3D run (the softened force is the 3D kernel's)",
                file=config.source,
                key="[gravity] enabled",
                value=True,
            )
        if grav is not None and any(box.periodic[:3]):
            # Ewald-corrected (lucy.physics.gravity.ewald): periodic on all three axes, gas only
            if not all(box.periodic[:3]):
                raise InputError(
                    "self-gravity needs a box periodic on all three axes or on none",
                    file=config.source,
                    key="[box] periodic",
                    value=list(box.periodic[:3]),
                )
            if self.sink_module is not None:
                raise InputError(
                    "sinks need an open box (their gravity has no Ewald correction)",
                    file=config.source,
                    key="[sinks] enabled",
                    value=True,
                )
            if grav.direct:
                raise InputError(
                    "the direct sum is for open boxes (a periodic box takes the tree + Ewald)",
                    file=config.source,
                    key="[gravity] method",
                    value="direct",
                )
            grav.periodic(box.size[:3])
        # whether every SPH row is gas (the types do not change during a run; found once)
        self.all_gas = particles.all_gas
        if not self.all_gas and config.time.stepping == "individual":
            raise InputError(
                "individual timesteps need every SPH row to be gas (boundary particles: "
                "global steps)",
                file=config.source,
                key="[time] stepping",
                value="individual",
            )
        self.outdir = Path(outdir if outdir is not None else config.output.dir)
        self.time = 0.0
        self.step_count = 0
        self.nlist: nb.NeighbourList | None = None
        self.n_rebuilds = 0
        self.aux: dict[str, np.ndarray] = {}  # integrator arrays that follow particle order
        # the rows evaluated at the next step: every evolved row (all, when all are gas)
        self.active = (
            np.arange(particles.n, dtype=np.int64) if self.all_gas else particles.evolved()
        )
        self.balsara = np.ones(particles.n)
        self._flag = np.zeros(particles.n, dtype=np.int8)
        self._pack: np.ndarray | None = None  # per-particle rows for the force loop
        self._pack_stale = False  # the rows belong to an old order of the particles
        self._work: np.ndarray | None = None  # the rows the last block event changed
        self._buffers: dict[str, np.ndarray] = {}  # block-event scratch (see _buffer)
        # (lists, drifts, max drift, rows whose h changed since the check) of this block event
        self._known_drifts: tuple | None = None
        self._initialised = False
        self._equal_m: tuple[weakref.ref, bool] | None = None  # (m, all equal): _equal_masses
        self._unsorted_builds = 0  # lazy list builds since the particles were last re-sorted
        # block steps: (bound of every drift since the build, largest speed, least R - support h)
        # while the lists hold, and whether some positions lag (aux t_x: the tick of each)
        self._drift_bound: np.ndarray | None = None
        # block steps, while the lists hold by the relative test (``nb.relative_excess``) only:
        # (the growth bound 2 max|v| t of every e_a since that test, the least R - support h -
        # e_a) and the e_a of the test
        self._relative: np.ndarray | None = None
        self._rel_excess: np.ndarray | None = None
        self._stale = False
        self._t_next: int | None = None  # block steps: the next event's tick, once found
        self._block_totals: BlockTotals | None = None  # see _run_energies
        p = particles
        ph = self.physics
        if not np.any(p.alpha):
            p.alpha[:] = ph.alpha
        if ph.alpha_switch != SWITCH_NONE:
            np.clip(p.alpha, ph.alpha_min, ph.alpha_max, out=p.alpha)
        self._t_eval = 0.0  # time of the last derivative evaluation
        self._last_dt = 0.0  # the last step (for the prediction of h)
        self.n_woken = 0  # particles woken early by the timestep limiter
        self.particle_updates = 0  # density + force evaluations of single particles so far
        self._t_now: int | None = None  # block timesteps: current time in ticks
        self._tick: float | None = None  # time per tick
        self._smax: int | None = None  # ticks per root step
        self._kmax: int | None = None
        self.next_output = 0  # index into output_times() of the next snapshot
        self.units = resolve_units(config)  # cgs values of the code units, or None
        self._e0: np.ndarray | None = None  # e_kin, e_therm, e_total, px, py, pz at t = 0
        self._resumed_from: Path | None = None  # the checkpoint this run continues

    def _use_water(self, config: Config, particles: Particles, outdir) -> None:
        # free-surface water (``lucy.physics.water``) in place of the gas dynamics
        from lucy.io.gauges import Gauges
        from lucy.physics.water.module import Water

        if config.time.stepping == "individual":
            raise InputError(
                "water runs take global steps",
                file=config.source,
                key="[time] stepping",
                value="individual",
            )
        self.hydro = Water.from_config(config, particles)
        self.modules[0] = self.hydro
        if config.output.gauge:
            q = self.hydro.params
            path = Path(outdir if outdir is not None else config.output.dir) / "gauges.csv"
            self.gauges = Gauges(config.output.gauge, path, q.kid, q.dim, q.sigma, q.support)
        from lucy.run.motions import water_motions

        self.motions.extend(water_motions(config, particles))  # ([wavemaker], [damping])

    # -- construction ---------------------------------------------------------------------
    @classmethod
    def from_config(
        cls,
        config: str | Path | dict | Config,
        overrides: list[str] | None = None,
        outdir: str | Path | None = None,
    ) -> Simulation:
        """Build a run from a TOML path, a built-in example name, a dict or a Config."""
        cfg = config if isinstance(config, Config) else load_config(config, overrides)
        particles, box, sinks = make_initial_state(cfg)
        return cls(particles, box, cfg, outdir=outdir, sinks=sinks)

    @classmethod
    def from_checkpoint(
        cls,
        source: str | Path,
        config: Config | None = None,
        outdir: str | Path | None = None,
        overrides: list[str] | None = None,
    ) -> Simulation:
        """Continue a run from a checkpoint file, or from the newest valid one in a directory
        (an invalid newer one is skipped with a warning on stderr).

        ``config`` (optional; default the checkpoint's own, with ``overrides`` applied) must
        agree with the checkpoint's config in every key outside :data:`RESUME_FREE_KEYS`;
        otherwise InputError (exit 2). The output directory defaults to the checkpoint's.
        Raises InputError when there is no usable checkpoint."""
        from lucy.io.checkpoint import CheckpointError, load_latest, read_checkpoint

        src = Path(source)
        try:
            ck = read_checkpoint(src) if src.is_file() else load_latest(src)
        except CheckpointError as exc:
            raise InputError(str(exc), file=str(src)) from None
        saved = config_from_dict(ck.config, source=str(ck.path))
        if config is None and overrides:
            config = config_from_dict(ck.config, source=str(ck.path), overrides=overrides)
        if config is not None:
            check_resume_config(config, saved, ck.path)
        cfg = config if config is not None else saved
        st = ck.state
        kw = {
            k.split("/", 1)[1]: v
            for k, v in st.items()
            if k.startswith("particles/") and k != "particles/dim"
        }
        particles = Particles(dim=int(st["particles/dim"]), **kw)
        box = Box(
            dim=int(st["box/dim"]),
            size=st["box/size"],
            periodic=st["box/periodic"],
            lo=st["box/lo"],
        )
        sim = cls(particles, box, cfg, outdir=outdir if outdir is not None else ck.path.parent)
        sim.load_state_dict(st)
        sim._resumed_from = ck.path
        sim._sink_log_from = sim.step_count
        return sim

    # -- state (checkpoints) --------------------------------------------------------------
    def state_dict(self) -> dict[str, Any]:
        """Everything a step reads, to continue the run bitwise identically.

        Keys: ``particles/<name>`` (every array of :class:`Particles`, in the in-memory order,
        Morton as of the last re-sort, and ``particles/dim``; with block steps, each position
        as of its tick ``aux/t_x``; ``particles/ptype``: the type of each row),
        ``sinks/<name>`` (every array of :class:`Sinks`), ``modules/<module>/<name>`` (each
        force module's ``state()``), ``motions/<name>/<field>`` (each motion's), ``aux/<name>``
        (but the block-event scratch, ``_EVENT_SCRATCH``), ``nlist/<field>`` (the neighbour lists
        as of their build, all but their entries ``idx`` and ``span``: loading makes the lists
        that were made again, each in the same order, ``lucy.domain.neighbours.remake``, as their
        pair order affects floating-point sums),
        ``box/<field>`` and the attributes named in :attr:`STATE_ATTRS` (None ones left out).
        Values are the live arrays (not copies) or Python scalars."""
        p = self.particles
        d: dict[str, Any] = {"particles/dim": int(p.dim)}
        for name in p.array_names():
            d[f"particles/{name}"] = getattr(p, name)
        for name, arr in self.sinks.state().items():
            d[f"sinks/{name}"] = arr
        for mod in self.modules:
            for name, arr in mod.state().items():
                d[f"modules/{mod.name}/{name}"] = arr
        for mot in self.motions:
            for name, arr in mot.state().items():
                d[f"motions/{mot.name}/{name}"] = arr
        for name, arr in self.aux.items():
            if name not in self._EVENT_SCRATCH:  # (each event writes them before reading)
                d[f"aux/{name}"] = arr
        if self.nlist is not None:
            # the lists as of their build, without their entries (made again on loading: half
            # a block-step checkpoint's bytes, 64^3 Sedov), but lists loaded with their entries
            # from an older checkpoint, which does not record how they were made (until the
            # next build)
            saved = getattr(self.nlist, "entries_saved", False)
            for f in dataclasses.fields(self.nlist):
                if saved or f.name not in ("idx", "span"):
                    d[f"nlist/{f.name}"] = getattr(self.nlist, f.name)
            if saved:
                d["nlist/idx"] = self.nlist.idx[: int(self.nlist.used[0])]  # (those in use)
        d["box/dim"] = int(self.box.dim)
        d["box/size"] = self.box.size
        d["box/periodic"] = self.box.periodic
        d["box/lo"] = self.box.lo
        for name in self.STATE_ATTRS:
            value = getattr(self, name)
            if isinstance(value, np.generic):
                value = value.item()  # numpy scalars are stored as Python scalars
            if value is not None:
                d[name] = value
        return d

    def load_state_dict(self, d: dict[str, Any]) -> None:
        """Restore a :meth:`state_dict` (arrays are copied). Unknown keys raise KeyError."""
        p = self.particles
        aux: dict[str, np.ndarray] = {}
        nl: dict[str, np.ndarray] = {}
        box: dict[str, Any] = {}
        sinks: dict[str, np.ndarray] = {}
        mods: dict[str, dict[str, np.ndarray]] = {}
        mots: dict[str, dict[str, np.ndarray]] = {}
        for key, value in d.items():
            group, sep, name = key.partition("/")
            if not sep:
                if key not in self.STATE_ATTRS:
                    raise KeyError(f"unknown state entry {key!r}")
                if isinstance(value, np.ndarray) and value.ndim > 0:
                    value = np.array(value, copy=True, order="C")
                elif isinstance(value, np.ndarray | np.generic):
                    value = value.item()
                setattr(self, key, value)
            elif group == "particles":
                if name == "dim":
                    p.dim = int(value)
                else:
                    setattr(p, name, np.array(value, copy=True, order="C"))
            elif group == "aux":
                aux[name] = np.array(value, copy=True, order="C")
            elif group == "nlist":
                nl[name] = np.array(value, copy=True, order="C")
            elif group == "box":
                box[name] = value
            elif group == "sinks":
                sinks[name] = np.array(value, copy=True, order="C")
            elif group == "modules":
                mod, _, field = name.partition("/")
                mods.setdefault(mod, {})[field] = np.array(value, copy=True, order="C")
            elif group == "motions":
                mot, _, field = name.partition("/")
                mots.setdefault(mot, {})[field] = np.array(value, copy=True, order="C")
            else:
                raise KeyError(f"unknown state entry {key!r}")
        if "divv_eval" in aux and "ddivv_eval" not in aux:
            # a checkpoint from before the second-order prediction: first order at first
            aux["ddivv_eval"] = np.zeros(len(aux["divv_eval"]))
        if "t1" in aux:
            # the block-event scratch (not saved)
            aux = self._event_scratch(len(aux["t1"])) | aux
            if "t_x" not in aux:  # (older: every position of the current time)
                aux["t_x"] = np.full(len(aux["t1"]), self._t_now, dtype=np.int64)
        self.aux = aux
        self.sinks = Sinks.from_state(sinks) if sinks else Sinks()
        self.all_gas = p.all_gas
        for mod in self.modules:
            if mod.name in mods:
                mod.load_state(mods.pop(mod.name))
        if mods:
            raise KeyError(f"state of unknown force modules {sorted(mods)}")
        for mot in self.motions:
            if mot.name in mots:
                mot.load_state(mots.pop(mot.name))
        if mots:
            raise KeyError(f"state of unknown motions {sorted(mots)}")
        self._t_next = None
        # (the lists of a checkpoint that lacks some of their fields, from an older lucy, are
        # made again at the next step)
        fields = {f.name for f in dataclasses.fields(nb.NeighbourList)}
        saved = bool(nl) and "idx" in nl
        if saved and "made_apart" not in nl:
            nl["made_apart"] = np.zeros(len(nl["built"]), dtype=np.bool_)  # (not read)
        if nl and "order" not in nl:
            nl["order"] = np.zeros(0, dtype=np.int64)  # (older lists: of sorted particles)
        remake = bool(nl) and "idx" not in nl and fields - {"idx", "span"} <= nl.keys()
        if remake:
            nl["span"] = np.zeros((len(nl["radius"]), 2), dtype=np.int64)
            nl["idx"] = np.empty(max(int(nl["used"][0]), 64), dtype=nb.INDEX)
        self.nlist = nb.NeighbourList(**nl) if nl and fields <= nl.keys() else None
        if remake and self.nlist is not None:
            nb.remake(self.nlist)
        elif saved and self.nlist is not None:
            self.nlist.entries_saved = True
        if box:
            self.box = Box(
                dim=int(box["dim"]), size=box["size"], periodic=box["periodic"], lo=box["lo"]
            )
        self.physics = Physics.from_config(self.config, p.dim)
        self._pack = None

    # -- neighbours -----------------------------------------------------------------------
    #: block-step work arrays that each event writes before it reads them: not re-sorted
    _EVENT_SCRATCH = ("dv", "dv_open", "du_imp", "du_open", "dt_cand", "new_len")

    @staticmethod
    def _event_scratch(n: int) -> dict[str, np.ndarray]:
        """The block-event scratch of ``n`` particles (``_EVENT_SCRATCH``), zeroed."""
        shapes = {"dv": (n, 3), "dv_open": (n, 3)}
        out = {k: np.zeros(shapes.get(k, n)) for k in Simulation._EVENT_SCRATCH}
        out["new_len"] = np.zeros(n, dtype=np.int64)
        return out

    def _permute(self, order: np.ndarray) -> None:
        self.particles.permute(order)
        for k, arr in self.aux.items():
            scratch = k in self._EVENT_SCRATCH
            self.aux[k] = np.empty_like(arr) if scratch else permuted(arr, order)
        self.balsara = permuted(self.balsara, order)
        if "is_active" in self.aux:
            self.active = np.flatnonzero(self.aux["is_active"]).astype(np.int64)
        elif not self.all_gas:
            self.active = self.particles.evolved()  # (every evolved row, in the new order)

    def _check_box(self) -> None:
        ph = self.physics
        per = self.box.periodic_lengths
        hmax = self.comm.max(float(self.particles.h.max()))
        for k in range(self.box.dim):
            if per[k] > 0 and ph.support * hmax * (1.0 + ph.skin) >= 0.5 * per[k]:
                raise HealthError(
                    f"kernel support {ph.support * hmax:.4g} reaches half the periodic box "
                    f"along axis {'xyz'[k]} ({per[k]:.4g}): use more particles or a larger box"
                )

    def rebuild_neighbours(self, grow: np.ndarray | None = None) -> None:
        """Sort particles along the Morton curve and rebuild the neighbour lists.

        ``grow`` (optional, per particle) multiplies the search radius of some particles (those
        whose h outgrew their list)."""
        ph = self.physics
        p = self.particles
        self._known_drifts = None  # (holds the old lists)
        self._sync_positions()
        self._drift_bound = None
        self._relative = self._rel_excess = None
        self.box.wrap(p.x)
        self._check_box()
        radius = ph.support * p.h * (1.0 + ph.skin)
        if grow is not None:
            radius = radius * grow
        # cells a little wider than nearly every search radius: most cells search only their
        # 26 neighbours (measured on a 64^3 box: 0.40 s a build against 0.64 s with cells of
        # 0.75 the median radius)
        # the one place where the rows of other domains within reach would be appended (halo
        # particles, with MPI); one domain: none
        self.comm.halo_rows(p.x, radius)
        grid = nb.make_grid(p.x, self.box, 1.02 * float(np.quantile(radius, 0.95)))
        order, start, rank = nb.spatial_order(p.x, grid, starts=True)
        # with block steps, unless every particle is active, the lists are made lazily: those
        # of the particles an event reads, when it reads them (the shock of a blast moves fast
        # and forces frequent rebuilds, but only its neighbourhood is active in between; an
        # event with half of them active needs only their lists)
        lazy = self.individual and self.active is not None and len(self.active) < p.n
        # the particles re-sorted at every full build, and at every SORT_EVERY-th lazy one:
        # in between, the lists are made in the cells' order as it is (``order``), while the
        # particles keep theirs, which drifts little between builds (a re-sort moves every
        # array of every particle; 64^3 Sedov: ~11 ms a build, ~4% of the block-step run)
        self._unsorted_builds = self._unsorted_builds + 1 if lazy else 0
        keep = lazy and self._unsorted_builds % SORT_EVERY != 0
        capacity = int(self.nlist.used[0]) if self.nlist is not None else 0
        # the old lists go first, before the re-sort: the peak memory holds one set of lists
        # (their entries' memory serves the new ones: fresh memory costs page faults). So do
        # the pair-loop rows of a full build (packed again as the loops need them); a lazy
        # build keeps their memory, the rows refilled with NaN (see _pack_array). (At 128^3
        # the re-sort's copy of an array of vectors was the run's peak, with both held.)
        reuse = [self.nlist.idx] if self.nlist is not None else None
        self.nlist = None
        if lazy and self._pack is not None:
            # (rows of an old order of the particles: NaN until packed again; not re-sorted,
            # every row still belongs to its particle)
            self._pack_stale = self._pack_stale or not keep
        else:
            self._pack = None
        if not keep:
            self._unsorted_builds = 0
            self._permute(order)
            radius = radius[order]
        if lazy:
            self.nlist = nb.lazy_lists(
                p.x, radius, grid, capacity, reuse, (start, rank), order if keep else None
            )
        else:
            self.nlist = nb.build_lists(p.x, radius, grid, reuse, (start, rank))
        del reuse
        self.n_rebuilds += 1
        if self.individual and "t_x" in self.aux:
            # every particle at its position of the build (``_sync_positions`` above): the
            # bound of the drifts starts at 0 (see ``_drift_block``)
            every = np.arange(p.n, dtype=np.int64)
            vmax, slack = nb.rows_speed_slack(every, self.aux["v_half"], p.h, ph.support, radius)
            self._drift_bound = np.array([0.0, vmax, slack])

    def _lists_of(self, parts: np.ndarray) -> None:
        """Make the (lazy) neighbour lists of ``parts`` that are not made yet."""
        if self.nlist is not None:
            nb.ensure_built(self.nlist, parts)

    def _drifts(self) -> tuple[np.ndarray, float]:
        nl = self.nlist
        known = self._known_drifts
        if known is not None and known[0] is nl:
            return known[1], known[2]
        self._sync_positions()
        d = nb.drifts(self.particles.x, nl.x0, nl.period)
        return d, float(d.max()) if len(d) else 0.0

    def ensure_neighbours(self) -> tuple[np.ndarray, float]:
        """Rebuild the lists unless they still cover every particle's support; returns every
        particle's drift since the build and the largest."""
        if self.nlist is not None and self.nlist.n == self.particles.n:
            d, dmax, valid = self._checked_drifts()
            if not self.comm.any(not valid):  # (a rebuild on every rank when one needs it)
                return d, dmax
            del d
        # no reference to the old lists is left here: the build frees them first
        self.rebuild_neighbours()
        # (every particle at its position of the build: no drift yet; a block event's buffer,
        # else a temporary: not held through the next build, whose peak memory it would add to)
        n = self.particles.n
        if not self.individual:
            return np.zeros(n), 0.0
        d = self._buffer("drift", n, np.float64)
        d.fill(0.0)
        return d, 0.0

    def _checked_drifts(self) -> tuple[np.ndarray, float, bool]:
        """(drifts, the largest, whether the lists are valid) of the current lists."""
        nl = self.nlist
        known = self._known_drifts
        h, support = self.particles.h, self.physics.support
        if known is not None and known[0] is nl:
            # a block event checked every list at its drift: only the h changed since
            d, dmax, rows = known[1], known[2], known[3]
            return d, dmax, bool(nb.lists_valid_rows(rows, h, support, nl.radius, d, dmax))
        d, dmax = self._drifts()
        if nb.lists_valid(h, support, nl.radius, d, dmax):
            return d, dmax, True
        if not nb.RELATIVE_LISTS:
            return d, dmax, False
        # (the drifts of neighbours that move together: e_a in place of d_a + dmax)
        e = self._buffer("rel_excess_check", len(d), np.float64)
        least = nb.relative_excess(nl, self.particles.x, h, support, d, dmax, e, self._buffers)
        return e, 0.0, least >= 0.0

    # -- derivatives ----------------------------------------------------------------------
    def compute_density(self, mode: int | None = None, curl: bool | None = None) -> None:
        """Density, h, Omega and velocity derivatives of the active particles
        (``Hydro.density``)."""
        self.hydro.density(self, mode, curl)

    def compute_derivatives(self, t_eval: float | None = None, rates: bool = True) -> None:
        """All time derivatives of the active particles from the current state, evaluated at
        time ``t_eval`` (default: the current time; it sets the step of the viscosity switch):
        each module prepares (hydro: density, EOS, switches), then adds its rates (unless
        ``rates`` is False: the preparation only)."""
        t_eval = self.time if t_eval is None else t_eval
        elapsed = t_eval - self._t_eval
        self._t_eval = t_eval
        elapsed = np.full(self.particles.n, elapsed)
        for mod in self.modules:
            mod.prepare(self, elapsed)  # (hydro's may re-sort the particles)
        if not rates:
            return
        act = self.active
        ts.zero_rows(act, self.particles.a, self.particles.du)
        for mod in self.modules:
            mod.add_rates(self, act)

    # -- time stepping --------------------------------------------------------------------
    @property
    def individual(self) -> bool:
        """True with individual (block) timesteps."""
        return self.config.time.stepping == "individual"

    @property
    def synchronised(self) -> bool:
        """True when every particle's state is at the current time (always with global steps;
        with individual ones after an event that ended every particle's step)."""
        if not self.individual or "t0" not in self.aux:
            return True
        return bool(np.all(self.aux["t0"] == self._t_now))

    def timestep(self) -> float:
        """Global: min over particles of C_cour h/vsig and C_force sqrt(h/|a|) (and dt_max).
        Individual: the time to the next block-timestep event."""
        if self.individual:
            self.initialise()
            return (self._next_event() - self._t_now) * self._tick
        ph = self.physics
        p = self.particles
        act = self.active
        dt_a = np.empty(p.n)
        ts.criteria(act, p.h, p.vsig, p.a, ph.courant, ph.c_force, dt_a)
        for mod in self.modules:
            mod.dt_limit(self, act, dt_a)
        dt = float(dt_a.min()) if len(act) == p.n else float(dt_a[act].min(initial=math.inf))
        return min(self.comm.min(dt), self.config.time.dt_max)

    def initialise(self) -> None:
        """Density and forces at the initial time (idempotent)."""
        if self._initialised:
            return
        if self.physics.continuity and not np.any(self.particles.rho):
            # initial densities (and h) by summation; evolved by the continuity equation after
            self.compute_density(mode=dens.MODE_GRADH)
        if self.individual:
            # (the integrator's start makes the rates, in its pass that also makes the pair
            # lists of the first kicks)
            self.compute_derivatives(rates=False)
            self.integrator.start(self)
        else:
            self.compute_derivatives()
        self._initialised = True

    def step(self, dt: float) -> None:
        """Advance by ``dt`` with the configured integrator (individual timesteps: to the next
        block event, which ``timestep()`` returned)."""
        self.integrator.step(self, dt)
        self.step_count += 1
        if self.sink_module is not None:
            self.sink_module.after_step(self)
            self._log_sink_events()

    def _log_sink_events(self) -> None:
        """Append the sink module's new events to ``outdir/sinks.csv``."""
        from lucy.io.energy import EnergyLog

        events = self.sink_module.events
        if not events:
            return
        if self._sink_log is None:
            self.outdir.mkdir(parents=True, exist_ok=True)
            resume = self._sink_log_from  # (rows after the checkpoint dropped)
            self._sink_log = EnergyLog(self.outdir / "sinks.csv", SINK_LOG_HEADER, resume)
        for row in events:
            self._sink_log.write(row)
        events.clear()

    def remove_rows(self, rows: np.ndarray) -> None:
        """Drop the SPH rows ``rows`` (gas accreted by sinks; global steps): every particle
        array and the integrator's, in order; the neighbour lists are made again."""
        p = self.particles
        keep = np.ones(p.n, dtype=np.bool_)
        keep[rows] = False
        idx = np.flatnonzero(keep)
        n = p.n
        for name in p.array_names():
            setattr(p, name, np.ascontiguousarray(getattr(p, name)[idx]))
        for k, arr in self.aux.items():
            if len(arr) == n:
                self.aux[k] = np.ascontiguousarray(arr[idx])
        self.balsara = np.ascontiguousarray(self.balsara[idx])
        self._flag = np.ascontiguousarray(self._flag[idx])
        self.all_gas = p.all_gas
        self.active = np.arange(p.n, dtype=np.int64) if self.all_gas else p.evolved()
        self.nlist = None
        self._pack = None
        self._known_drifts = None
        self._equal_m = None
        self._block_totals = None

    # -- individual (block) timesteps -----------------------------------------------------
    def root_step(self) -> float:
        """The longest block step: the output interval halved until it is <= dt_max."""
        tc = self.config.time
        dt_out = self.config.output.dt or tc.t_end / 10.0
        root = dt_out
        while root > tc.dt_max:
            root *= 0.5
        return root

    def _buffer(self, name: str, size: int, dtype=np.int64) -> np.ndarray:
        """The first ``size`` entries of a scratch array kept across block events (grown by
        half when short): fresh large arrays in every event cost page faults (kernel time)."""
        buf = self._buffers.get(name)
        if buf is None or len(buf) < size:
            buf = np.empty(max(size, int(1.5 * len(buf)) if buf is not None else size), dtype)
            self._buffers[name] = buf
        return buf[:size]

    def _drift_to(self, rows: np.ndarray, t: int, d: np.ndarray | None = None) -> None:
        # the particles ``rows`` to tick t (``nb.drift_rows``), with ``d``: their drifts
        # since the build of the lists
        p = self.particles
        nl = self.nlist
        box = self.box
        lists = d is not None and nl is not None and nl.n == p.n
        nb.drift_rows(
            rows,
            p.x,
            self.aux["v_half"],
            self.aux["t_x"],
            np.int64(t),
            self._tick,
            box.lo,
            box.periodic_lengths,
            box.dim,
            nl.x0 if lists else np.zeros((0, 3)),
            nl.period if lists else np.zeros(3),
            d if lists else np.zeros(0),
        )

    def _sync_positions(self, t: int | None = None) -> None:
        """Block steps: drift every particle whose position lags to tick ``t`` (default the
        current one): the positions of all at one time (a list build, a snapshot, the end of a
        run; see ``_drift_block``)."""
        if not self.individual or "t_x" not in self.aux:
            return
        t = self._t_now if t is None else t
        if not self._stale and t == self._t_now:
            return
        self._drift_to(np.arange(self.particles.n, dtype=np.int64), t)
        self._stale = False

    def _next_event(self) -> int:
        """The tick of the next block event (the earliest step end; found once an event)."""
        if self._t_next is None:
            self._t_next = int(self.comm.min(int(self.aux["t1"].min())))
        return self._t_next

    # -- diagnostics ----------------------------------------------------------------------
    def energies(self) -> dict[str, float]:
        """e_kin, e_therm, e_pot (every module's potential energy), e_total and the momentum of
        the gas, summed over every rank."""
        return self._energy_dict(self.comm.sum(self.particles.totals()))

    def _run_energies(self) -> dict[str, float]:
        """``energies()``, with block steps summed again only where the events changed v or u
        since the last call (``BlockTotals``: the same sums)."""
        p = self.particles
        if not self.individual:
            return self.energies()
        bt = self._block_totals
        if bt is None or not bt.bound_to(p.m, p.v, p.u):
            bt = self._block_totals = BlockTotals(p.m, p.v, p.u)
        return self._energy_dict(self.comm.sum(bt.totals()))

    def _energy_dict(self, totals: np.ndarray) -> dict[str, float]:
        ek, et, *mom = totals
        e_pot = 0.0
        for mod in self.field_modules:
            e = mod.energy(self)
            e_pot += e.get("e_pot", 0.0)
            if "e_kin" in e:  # (sinks: their kinetic energy and momentum)
                ek = ek + e["e_kin"]
                mom = [mom[0] + e["px"], mom[1] + e["py"], mom[2] + e["pz"]]
        return {
            "e_kin": float(ek),
            "e_therm": float(et),
            "e_pot": float(e_pot),
            # (without potential energy exactly the sum of before: 0.0 is added to nothing)
            "e_total": float(ek + et + e_pot) if self.field_modules else float(ek + et),
            "px": float(mom[0]),
            "py": float(mom[1]),
            "pz": float(mom[2]),
        }

    #: what a block event changes of an inactive neighbour (its predicted state, drifted
    #: density and h, and their pressure and sound speed)
    PREDICTED: tuple[str, ...] = ("x", "v", "u", "rho", "h", "P", "cs")

    def check_health(
        self,
        dt: float | None = None,
        rows: np.ndarray | None = None,
        predicted: np.ndarray | None = None,
    ) -> None:
        """Stop (:class:`HealthError`, exit 3) when the state is unphysical.

        Checks (numpy reductions over the arrays, once per step): NaN/inf in any float array of
        the particles (and the Balsara factors), u < 0, rho <= 0, h outside ``[hydro] h_min``,
        ``h_max``, a particle outside ``[box] open_extent`` on an open axis and, with ``dt``,
        a timestep below ``[time] dt_min`` (default 1e-12 t_end). The error names the
        ParticleIDs, the quantity and the time; its ``indices`` attribute holds the offending
        particles (in memory order). ``rows``: check only these particles' values (those a
        block event changed; the positions of the others drift with their finite velocities),
        except for the open-box extent, which is checked for every particle; ``predicted``
        (with ``rows``): particles of which only the arrays of ``PREDICTED`` changed, checked
        there only."""
        p = self.particles

        known: dict[str, tuple[float, float, float]] = {}

        def stats(arr: np.ndarray) -> tuple[float, float, float]:
            # (sum, min, max) over the checked rows
            if rows is not None:
                return self.comm.stats(*row_stats(arr, rows))
            with np.errstate(all="ignore"):
                s = float(np.add.reduce(arr, axis=None))
                return self.comm.stats(s, float(arr.min()), float(arr.max()))

        arrays = [
            (name, getattr(p, name)) for name in p.array_names() if name not in self.HEALTH_EXEMPT
        ]
        arrays.append(("balsara", self.balsara))
        arrays = [(name, arr) for name, arr in arrays if arr.dtype.kind == "f" and arr.size]
        if rows is not None:
            # (two passes: the predicted state's arrays over both sets of rows, the others
            # over the active ones)
            both = rows if predicted is None else np.concatenate([rows, predicted])
            for sel, at in ((True, both), (False, rows)):
                part = [a for a in arrays if (predicted is None or a[0] in self.PREDICTED) == sel]
                stats_part = [self.comm.stats(*s) for s in rows_stats([a[1] for a in part], at)]
                known.update(zip([a[0] for a in part], stats_part, strict=True))
        for name, arr in arrays:
            if rows is not None:
                total = known[name][0]
            else:
                with np.errstate(all="ignore"):
                    total = self.comm.stats(float(np.add.reduce(arr, axis=None)), 0.0, 0.0)[0]
            if math.isfinite(total):
                continue
            bad = ~np.isfinite(arr)
            if bad.ndim > 1:
                bad = bad.any(axis=1)
            if bad.any():  # else: a finite sum that overflowed
                raise self._health_error(f"non-finite {name}", bad)

        def stats_of(name: str) -> tuple[float, float, float]:
            return known[name] if name in known else stats(getattr(p, name))

        if p.n and stats_of("u")[1] < 0.0:
            raise self._health_error("negative internal energy u", p.u < 0.0, p.u)
        if p.n and stats_of("rho")[1] <= 0.0 and self._initialised:
            raise self._health_error("non-positive density rho", p.rho <= 0.0, p.rho)
        hy = self.config.hydro
        if p.n and hy.h_min > 0.0 and stats_of("h")[1] < hy.h_min:
            what = f"smoothing length below [hydro] h_min = {hy.h_min:.4g}: h"
            raise self._health_error(what, p.h < hy.h_min, p.h)
        if p.n and math.isfinite(hy.h_max) and stats_of("h")[2] > hy.h_max:
            what = f"smoothing length above [hydro] h_max = {hy.h_max:.4g}: h"
            raise self._health_error(what, p.h > hy.h_max, p.h)
        f = self.config.box.open_extent
        if p.n and f > 0.0 and not all(self.box.periodic[: self.box.dim]):
            self._sync_positions()
            box = self.box
            for k in range(box.dim):
                if box.periodic[k]:
                    continue
                c = box.lo[k] + 0.5 * box.size[k]
                half = 0.5 * f * box.size[k]
                xk = p.x[:, k]
                if float(xk.min()) < c - half or float(xk.max()) > c + half:
                    what = (
                        f"particle left the open box ([box] open_extent = {f:g}: "
                        f"{'xyz'[k]} in [{c - half:.4g}, {c + half:.4g}]): {'xyz'[k]}"
                    )
                    raise self._health_error(what, np.abs(xk - c) > half, xk)
        if dt is not None:
            self._check_dt(dt)

    def _check_dt(self, dt: float) -> None:
        """HealthError when ``dt`` is below ``[time] dt_min`` (default 1e-12 t_end) or NaN;
        names the particle that limits the timestep."""
        dt_min = self.config.time.dt_min or 1e-12 * self.config.time.t_end
        if dt >= dt_min:  # False for NaN; inf is fine (nothing limits the step)
            return
        p = self.particles
        with np.errstate(divide="ignore", invalid="ignore"):
            amag = np.sqrt(np.einsum("ij,ij->i", p.a, p.a))
            crit = np.fmin(
                self.physics.courant * p.h / p.vsig, self.physics.c_force * np.sqrt(p.h / amag)
            )
        bad = np.zeros(p.n, dtype=bool)
        if p.n:
            bad[int(np.nanargmin(crit)) if np.isfinite(crit).any() else 0] = True
        raise self._health_error(
            f"timestep dt = {dt:.3g} below [time] dt_min = {dt_min:.3g}; limited by", bad
        )

    def _health_error(
        self, what: str, mask: np.ndarray, values: np.ndarray | None = None
    ) -> HealthError:
        idx = np.flatnonzero(mask)
        ids = ", ".join(str(int(i)) for i in self.particles.ids[idx[:5]])
        more = f" (and {idx.size - 5} more)" if idx.size > 5 else ""
        val = ""
        if values is not None and values.ndim == 1 and idx.size:
            val = f" = {float(values[idx[0]]):.4g}"
        label = "particle IDs" if idx.size > 1 else "particle ID"
        err = HealthError(
            f"{what}{val} for {label} {ids}{more} at t = {self.time:.6g} (step {self.step_count})"
        )
        err.indices = idx
        return err

    # -- output ---------------------------------------------------------------------------
    def output_times(self) -> np.ndarray:
        t_end = self.config.time.t_end
        dt_out = self.config.output.dt or t_end / 10.0
        n = int(math.floor(t_end / dt_out * (1 + 1e-12)))
        times = [k * dt_out for k in range(1, n + 1) if k * dt_out < t_end * (1 - 1e-12)]
        return np.array(times + [t_end])

    def write_snapshot(
        self, index: int, prefix: str = "snapshot", extra: dict[str, np.ndarray] | None = None
    ) -> Path:
        """Write ``outdir/<prefix>_NNNN.hdf5`` (atomically), with ``/Units`` when the run has
        units; ``extra`` adds per-particle datasets. Returns the path."""
        from lucy.io import write_snapshot

        self.outdir.mkdir(parents=True, exist_ok=True)
        self._sync_positions()
        fields: dict[str, np.ndarray] = {}
        for mod in self.modules if prefix == "snapshot" else ():  # (not in a crash dump)
            fields.update(mod.snapshot_fields(self))
        extra = {**fields, **(extra or {})} or None
        path = self.outdir / f"{prefix}_{index:04d}.hdf5"
        write_snapshot(
            path,
            self.particles,
            self.box,
            self.time,
            parameters=self.config.to_dict(),
            units=self.units,
            extra=extra,
            sinks=self.sinks,
            kernel=self.config.hydro.kernel,
        )
        return path

    def write_checkpoint(self, path: str | Path | None = None, keep: int = 2) -> Path:
        """Write the complete state (:meth:`state_dict`) and the config atomically to ``path``
        (default ``outdir/checkpoint_NNNNNN.h5``, NNNNNN = the step count) and keep the newest
        ``keep`` checkpoints of the output directory."""
        from lucy import __version__
        from lucy.io.checkpoint import checkpoint_path, prune_checkpoints, write_checkpoint

        self.outdir.mkdir(parents=True, exist_ok=True)
        path = Path(path) if path is not None else checkpoint_path(self.outdir, self.step_count)
        meta = {
            "lucy_version": __version__,
            "time": np.float64(self.time),
            "step": np.int64(self.step_count),
            "numba_threads": np.int32(numba.get_num_threads()),
        }
        write_checkpoint(path, self.state_dict(), self.config.to_dict(), meta)
        if path.parent == self.outdir:
            prune_checkpoints(self.outdir, keep=keep)
        return path

    def _prepare_outdir(self) -> None:
        """Create the output directory and check that it is writable (InputError, exit 2)."""
        d = self.outdir
        probe = d / f".lucy-write-test-{os.getpid()}"
        try:
            d.mkdir(parents=True, exist_ok=True)
            with open(probe, "wb") as fh:
                fh.write(b"lucy")
            probe.unlink()
        except OSError as exc:
            probe.unlink(missing_ok=True) if d.is_dir() else None
            if exc.errno in (errno.ENOSPC, errno.EDQUOT):
                raise _output_error(d, exc) from None
            raise InputError(
                f"output directory is not writable ({exc.strerror or exc})", file=str(d)
            ) from None

    def _crash(self, exc: HealthError) -> HealthError:
        """An emergency snapshot ``outdir/crash_NNNN.hdf5`` (NNNN = step count, with a
        ``HealthFlag`` dataset marking the offending particles) and the error to raise."""
        flag = np.zeros(self.particles.n, dtype=np.int8)
        idx = getattr(exc, "indices", None)
        if idx is not None:
            flag[idx] = 1
        try:
            path = self.write_snapshot(self.step_count, prefix="crash", extra={"HealthFlag": flag})
            note = f"emergency snapshot {path}"
        except (OSError, ValueError) as err:
            note = f"no emergency snapshot ({err.__class__.__name__}: {err})"
        out = HealthError(f"{exc}; {note}")
        out.indices = idx
        return out

    def _energy_vector(self) -> np.ndarray:
        e = self.energies()
        return np.array([e[k] for k in ENERGY_KEYS])

    def run(self, progress: bool | None = None, quiet: bool = False) -> dict[str, Any]:
        """Run to ``[time] t_end``, writing snapshots, checkpoints and ``energy.csv`` to the output
        dir; a run made by :meth:`from_checkpoint` continues where the checkpoint left off.

        Checkpoints are written at every snapshot, every ``[output] checkpoint_every`` minutes
        of wall-clock time, every ``checkpoint_every_steps`` steps, on reaching ``max_steps`` and
        on SIGINT/SIGTERM (then :class:`Interrupted` is raised: exit 130/143). Health failures
        raise :class:`HealthError` (exit 3) after an emergency snapshot; a failed write raises
        :class:`OutputError` (exit 1), an unwritable output directory InputError (exit 2).

        Returns a summary dict (steps, wall time, energy drift, snapshots written)."""
        from lucy.io.energy import EnergyLog
        from lucy.run.progress import RunProgress
        from lucy.run.signals import SignalGuard

        t_end = self.config.time.t_end
        ocfg = self.config.output
        wall0 = _time.perf_counter()
        # (found again: the masses, velocities may have been set since)
        self._equal_m = None
        self._block_totals = None
        self._prepare_outdir()
        resumed = self._resumed_from is not None
        snaps: list[Path] = []
        out_times = self.output_times()
        max_steps = self.config.time.max_steps
        energy_path = self.outdir / "energy.csv"
        every = ocfg.energy_every
        ck_wall = 60.0 * ocfg.checkpoint_every
        ck_steps = ocfg.checkpoint_every_steps
        last_ck: Path | None = self._resumed_from
        ck_step = self.step_count if resumed else None  # step of the last checkpoint
        self._drop_stale_checkpoints()
        with SignalGuard() as sig:
            try:
                if not resumed:
                    self.initialise()
                    self.check_health()
                    self._e0 = self._energy_vector()
                    with _writing(self.outdir / "snapshot_0000.hdf5"):
                        snaps.append(self.write_snapshot(0))
                with _writing(energy_path):
                    log = EnergyLog(
                        energy_path, ENERGY_HEADER, None if not resumed else self.step_count
                    )
                with log, RunProgress(t_end, enabled=progress, quiet=quiet) as bar:
                    if not resumed:
                        with _writing(energy_path):
                            log.write(self._energy_row(0.0, self.energies()))
                        last_ck = self._checkpoint(log)  # with snapshot 0
                        ck_step = self.step_count
                    t_ck = _time.perf_counter()
                    while True:
                        halt = sig.signum is not None or (
                            bool(max_steps) and self.step_count >= max_steps
                        )
                        if halt or self.next_output >= len(out_times):
                            if halt and ck_step != self.step_count:
                                last_ck = self._checkpoint(log)
                            break
                        t_next = out_times[self.next_output]
                        dt = self.timestep()
                        self._check_dt(dt)
                        land = self.time + dt >= t_next * (1 - 1e-12) - 1e-300
                        if land:
                            dt = t_next - self.time
                        self.step(dt)
                        if land:
                            self.time = float(t_next)
                        # block steps: the rows the event changed
                        if self.individual:
                            self.check_health(
                                rows=self.active, predicted=self._work[len(self.active) :]
                            )
                        else:
                            self.check_health()
                        if self.step_count % every == 0 or land:
                            with _writing(energy_path):
                                log.write(self._energy_row(dt, self._run_energies()))
                        ck = sig.signum is not None
                        if land:
                            self.next_output += 1
                            name = f"snapshot_{self.next_output:04d}.hdf5"
                            with _writing(self.outdir / name):
                                snaps.append(self.write_snapshot(self.next_output))
                            ck = True
                        if ck_steps and self.step_count % ck_steps == 0:
                            ck = True
                        if ck_wall > 0.0 and _time.perf_counter() - t_ck >= ck_wall:
                            ck = True
                        if ck:
                            last_ck = self._checkpoint(log)
                            ck_step = self.step_count
                            t_ck = _time.perf_counter()
                        bar.update(self.time, dt, self.step_count)
            except HealthError as exc:
                raise self._crash(exc) from None
            if sig.signum is not None:
                raise Interrupted(
                    f"interrupted by {sig.name} at t = {self.time:.6g} (step {self.step_count}); "
                    f"checkpoint {last_ck}; continue with: lucy resume {self.outdir}",
                    exit_code=sig.exit_code,
                )
        self._sync_positions()  # (every position of the end time)
        e0 = self._e0 if self._e0 is not None else self._energy_vector()
        e1 = self._energy_vector()
        wall = _time.perf_counter() - wall0
        scale = max(abs(float(e0[3])), 1e-300)
        return {
            "steps": self.step_count,
            "time": self.time,
            "wall_s": wall,
            "energy_drift": (float(e1[3]) - float(e0[3])) / scale,
            "snapshots": [str(s) for s in snaps],
            "energy_csv": str(energy_path),
            "checkpoint": str(last_ck) if last_ck is not None else None,
            "resumed_from": str(self._resumed_from) if self._resumed_from else None,
        }

    def _drop_stale_checkpoints(self) -> None:
        """Delete checkpoints of the output directory from later than the current step (a
        fresh run replaces an old one there; a run resumed from an older checkpoint replaces
        what came after it), so that they are neither kept over new ones nor resumed from."""
        from lucy.io.checkpoint import list_checkpoints, read_step

        for path in list_checkpoints(self.outdir):
            if self._resumed_from is None or read_step(path) > self.step_count:
                if self._resumed_from is None or path.resolve() != self._resumed_from.resolve():
                    path.unlink(missing_ok=True)

    def _checkpoint(self, log) -> Path:
        from lucy.io.checkpoint import checkpoint_path

        path = checkpoint_path(self.outdir, self.step_count)
        with _writing(path):
            log.flush()
            return self.write_checkpoint(path)

    def _energy_row(self, dt: float, e: dict[str, float]) -> list:
        return [repr(float(self.time)), self.step_count, repr(float(dt))] + [
            repr(float(e[k])) for k in ENERGY_KEYS
        ]


#: config keys that may differ between a run and its resumption (they do not change the
#: evolution: output location and cadence, step limit, health-check thresholds)
RESUME_FREE_KEYS = frozenset(
    {
        ("output", "dir"),
        ("output", "energy_every"),
        ("output", "checkpoint_every"),
        ("output", "checkpoint_every_steps"),
        ("output", "bodies_every"),
        ("time", "max_steps"),
        ("time", "dt_min"),
        ("hydro", "h_min"),
        ("hydro", "h_max"),
        ("box", "open_extent"),
    }
)


def check_resume_config(config: Config, saved: Config, checkpoint: str | Path) -> None:
    """InputError (exit 2) naming the first key, outside :data:`RESUME_FREE_KEYS`, in which
    ``config`` differs from the checkpoint's ``saved`` config."""
    new, old = config.to_dict(), saved.to_dict()
    for section in sorted(set(new) | set(old)):
        a, b = new.get(section, {}), old.get(section, {})
        for key in sorted(set(a) | set(b)):
            if (section, key) in RESUME_FREE_KEYS or a.get(key) == b.get(key):
                continue
            raise InputError(
                f"differs from the checkpoint {checkpoint} ({b.get(key, '(unset)')!r}); "
                "resume with the same physics",
                file=config.source,
                key=f"[{section}] {key}",
                value=a.get(key, "(unset)"),
            )


class _writing:
    """Context manager: an OSError while writing ``path`` becomes :class:`OutputError`
    (exit 1; disk full, quota, I/O error) with one line naming the file."""

    def __init__(self, path: Path) -> None:
        self.path = path

    def __enter__(self) -> None:
        return None

    def __exit__(self, tp, exc, tb) -> bool:
        if exc is not None and isinstance(exc, OSError):
            raise _output_error(self.path, exc) from None
        return False


def _output_error(path: Path, exc: OSError) -> OutputError:
    text = str(exc)
    full = exc.errno in (errno.ENOSPC, errno.EDQUOT) or "No space left" in text
    reason = "disk full (No space left on device)" if full else (exc.strerror or text)
    reason = " ".join(str(reason).split())[:200]
    return OutputError(
        f"{path}: cannot write: {reason}; earlier snapshots and the last checkpoint are intact "
        "(free space, then continue with --resume)"
    )


def make_initial_conditions(cfg: Config) -> tuple[Particles, Box]:
    """Particles and box from the config's IC file or built-in setup ([box] periodic wins)."""
    particles, box, _ = make_initial_state(cfg)
    return particles, box


def make_initial_state(cfg: Config) -> tuple[Particles, Box, Sinks]:
    """Particles (gas and boundary rows), box and sinks from the config's IC file or built-in
    setup ([box] periodic wins). An IC file's gas needs ``InternalEnergy`` with an ideal-gas
    EOS."""
    from lucy.setups import SETUPS

    ic = cfg.initial_conditions
    per = cfg.box.periodic
    override = None
    if per is not None:
        override = [per] * 3 if isinstance(per, bool) else list(per)
    sinks = Sinks()
    if ic.file is not None:
        from lucy.io import read_initial_state

        particles, box, sinks = read_initial_state(
            ic.file, periodic_override=override, needs_internal_energy=cfg.hydro.eos == "ideal"
        )
        n_gas = particles.count(types.GAS)
        if not np.any(particles.h) and n_gas:
            # first guess from the mean density; the h-rho iteration does the rest
            vol = box.volume if box.volume > 0 else 1.0
            particles.h[:] = cfg.hydro.hfact * (vol / n_gas) ** (1.0 / particles.dim)
    else:
        setup = SETUPS[ic.setup]
        params = setup.Params(**ic.params)
        if not cfg.geometry.empty and ic.setup != "boxes":
            raise InputError(
                'geometry boxes need setup = "boxes"',
                file=cfg.source,
                key="[initial_conditions] setup",
                value=ic.setup,
            )
        try:
            # (the water setups read the geometry and [water]: the whole config)
            built = setup.build(params, cfg if getattr(setup, "NEEDS_CONFIG", False) else cfg.hydro)
        except InputError as exc:
            raise InputError(str(exc), file=cfg.source) from None
        particles, box = built[:2]
        if len(built) == 3:  # (a setup with sinks: h_acc, softening 0 -> from [sinks])
            sinks = built[2]
            sinks.h_acc[sinks.h_acc == 0.0] = cfg.sinks.h_acc
            sinks.eps[sinks.eps == 0.0] = cfg.sinks.h_soft_sinkgas
        if override is not None:
            box = Box(dim=box.dim, size=box.size, periodic=override, lo=box.lo)
    if override is not None and len(override) not in (1, 3):
        raise InputError(
            "must be a bool or a list of 3 bools", file=cfg.source, key="[box] periodic", value=per
        )
    return particles, box, sinks
