"""Checkpoints: the complete state of a run, to continue it bitwise identically.

A checkpoint is an HDF5 file ``DIR/checkpoint_NNNNNN.h5`` (NNNNNN = the step count), written
atomically (a temporary file, fsync, rename, fsync of the directory); the newest two are kept,
so the previous one survives until the new one is whole.

Layout:

``/state/<key>`` (datasets)
    one per entry of :meth:`lucy.run.simulation.Simulation.state_dict` (keys such as
    ``particles/x``, ``nlist/x0``, ``time``), arrays in their in-memory order and dtype,
    scalars as 0-d datasets with the attribute ``kind = "scalar"``.
``/`` (attributes)
    ``format`` = "lucy-checkpoint", ``version``, ``lucy_version``, ``time``, ``step``,
    ``numba_threads``, ``config`` (the resolved config, JSON) and ``sha256``: the SHA-256 of the
    payload (every key, dtype, shape and the raw bytes, in key order, and the config text),
    verified on load, so that a truncated or corrupted file is detected.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import sys
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import h5py
import numpy as np

FORMAT = "lucy-checkpoint"
#: the format version: 2, neighbour lists as span (N, 2) and lazy-build fields (to 5cf54a6);
#: 3, particle types (``particles/ptype``), e_pot in the energies (``_e0``), force modules
VERSION = 3
_NAME = re.compile(r"^checkpoint_(\d+)\.h5$")


class CheckpointError(ValueError):
    """A checkpoint file that cannot be used (truncated, corrupted, not a checkpoint)."""


class CheckpointVersionError(CheckpointError):
    """A whole checkpoint of another format version: refused, not skipped as corrupt."""


@dataclass
class Checkpoint:
    """A checkpoint read back: ``state`` (key -> array or Python scalar), ``config`` (the
    nested config dict), ``meta`` (the root attributes)."""

    path: Path
    state: dict[str, Any]
    config: dict[str, Any]
    meta: dict[str, Any] = field(default_factory=dict)


def checkpoint_path(outdir: str | os.PathLike, step: int) -> Path:
    """``outdir/checkpoint_NNNNNN.h5`` for a step count."""
    return Path(outdir) / f"checkpoint_{int(step):06d}.h5"


def read_step(path: str | os.PathLike) -> int:
    """The step count in a checkpoint's file name (``checkpoint_000123.h5`` -> 123; -1 when the
    name does not have that form)."""
    m = _NAME.match(Path(path).name)
    return int(m.group(1)) if m else -1


def list_checkpoints(outdir: str | os.PathLike) -> list[Path]:
    """The checkpoint files in ``outdir``, newest (highest step) first."""
    d = Path(outdir)
    if not d.is_dir():
        return []
    found = []
    for p in d.iterdir():
        m = _NAME.match(p.name)
        if m and p.is_file():
            found.append((int(m.group(1)), p))
    return [p for _, p in sorted(found, reverse=True)]


# ------------------------------------------------------------------------------------------
# payload and checksum
# ------------------------------------------------------------------------------------------
def _as_array(value: Any) -> np.ndarray:
    arr = np.asarray(value)
    if arr.dtype.kind in "OUS":
        raise TypeError(f"cannot store {type(value).__name__} {value!r} in a checkpoint")
    return np.ascontiguousarray(arr)


def payload_digest(state: Mapping[str, Any], config_json: str) -> str:
    """SHA-256 (hex) of the checkpoint payload: keys, dtypes, shapes, bytes and the config."""
    h = hashlib.sha256()
    for key in sorted(state):
        arr = _as_array(state[key])
        h.update(key.encode() + b"\0" + arr.dtype.str.encode() + repr(arr.shape).encode())
        h.update(memoryview(arr).cast("B") if arr.size else b"")
    h.update(b"config\0" + config_json.encode())
    return h.hexdigest()


# ------------------------------------------------------------------------------------------
# writing
# ------------------------------------------------------------------------------------------
def write_checkpoint(
    path: str | os.PathLike,
    state: Mapping[str, Any],
    config: Mapping[str, Any],
    meta: Mapping[str, Any] | None = None,
) -> Path:
    """Write ``state`` (key -> array or scalar) and ``config`` atomically to ``path``.

    The file appears (or replaces an older one) only once complete and on disk; on any error,
    including KeyboardInterrupt, the temporary file is removed and ``path`` is untouched.
    """
    from lucy.io.snapshot import _fsync_dir, _fsync_path, _json_default

    path = Path(path)
    config_json = json.dumps(config, default=_json_default, sort_keys=True)
    digest = payload_digest(state, config_json)
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    try:
        with h5py.File(tmp, "w") as f:
            g = f.create_group("state")
            for key in sorted(state):
                value = state[key]
                ds = g.create_dataset(key, data=_as_array(value))
                if np.ndim(value) == 0 and not isinstance(value, np.ndarray):
                    ds.attrs["kind"] = "scalar"
            f.attrs["format"] = FORMAT
            f.attrs["version"] = np.int32(VERSION)
            f.attrs["config"] = config_json
            f.attrs["sha256"] = digest
            for key, value in (meta or {}).items():
                f.attrs[key] = value
            f.flush()
        _fsync_path(tmp)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    _fsync_dir(path.parent)
    return path


def prune_checkpoints(outdir: str | os.PathLike, keep: int = 2) -> None:
    """Delete all but the newest ``keep`` checkpoints in ``outdir``."""
    for p in list_checkpoints(outdir)[keep:]:
        p.unlink(missing_ok=True)


# ------------------------------------------------------------------------------------------
# reading
# ------------------------------------------------------------------------------------------
def _text(value) -> str:
    return value.decode() if isinstance(value, bytes) else str(value)


def read_checkpoint(path: str | os.PathLike) -> Checkpoint:
    """Read and verify a checkpoint; :class:`CheckpointError` if it is unusable."""
    path = Path(path)
    try:
        with h5py.File(path, "r") as f:
            if _text(f.attrs.get("format", "")) != FORMAT:
                raise CheckpointError("not a lucy checkpoint")
            version = int(f.attrs.get("version", -1))
            if version != VERSION:
                raise CheckpointVersionError(
                    f"{path.name} has checkpoint format version {version}, this lucy reads "
                    f"version {VERSION}"
                    + (
                        " (version 2: lucy before particle types and force modules, 5cf54a6)"
                        if version == 2
                        else ""
                    )
                    + ": start the run again, or finish it with the lucy that wrote it"
                )
            meta = {
                k: (_text(v) if isinstance(v, bytes | str) else np.asarray(v).item())
                for k, v in f.attrs.items()
                if k != "config"
            }
            config_json = _text(f.attrs["config"])
            state: dict[str, Any] = {}

            def visit(name: str, obj) -> None:
                if isinstance(obj, h5py.Dataset):
                    arr = obj[()]
                    if _text(obj.attrs.get("kind", "")) == "scalar":
                        arr = np.asarray(arr).item()
                    elif not isinstance(arr, np.ndarray):
                        arr = np.asarray(arr)
                    state[name] = arr

            f["state"].visititems(visit)
    except CheckpointError:
        raise
    except (OSError, KeyError, ValueError, TypeError, RuntimeError) as exc:
        raise CheckpointError(f"unreadable ({type(exc).__name__}: {exc})") from None
    if payload_digest(state, config_json) != meta.get("sha256"):
        raise CheckpointError("checksum mismatch (corrupted or truncated)")
    return Checkpoint(path=path, state=state, config=json.loads(config_json), meta=meta)


def load_latest(
    outdir: str | os.PathLike,
    warn: Callable[[str], None] | None = None,
    quarantine: bool = True,
) -> Checkpoint:
    """The newest valid checkpoint in ``outdir``.

    Invalid newer ones are reported through ``warn`` (default: one line on stderr) and, with
    ``quarantine``, renamed to ``*.h5.corrupt`` so that later runs do not trip on them again.
    Raises :class:`CheckpointError` when there is no valid checkpoint.
    """
    if warn is None:

        def warn(msg: str) -> None:
            print(f"lucy: warning: {msg}", file=sys.stderr, flush=True)

    paths = list_checkpoints(outdir)
    if not paths:
        raise CheckpointError("no checkpoint to resume from")
    bad: list[tuple[Path, str]] = []
    for p in paths:
        try:
            ck = read_checkpoint(p)
        except CheckpointVersionError:
            raise
        except CheckpointError as exc:
            bad.append((p, str(exc)))
            continue
        for q, why in bad:
            warn(f"checkpoint {q} is not usable ({why}); resuming from {p} instead")
            if quarantine:
                try:
                    q.replace(q.with_name(q.name + ".corrupt"))
                except OSError:
                    pass
        return ck
    why = "; ".join(f"{q.name}: {w}" for q, w in bad)
    raise CheckpointError(f"no valid checkpoint ({why})")
