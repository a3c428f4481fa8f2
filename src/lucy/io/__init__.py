"""Input/output: GADGET-style HDF5 snapshots and initial-condition files."""

from lucy.io.snapshot import (
    Snapshot,
    kernel_gamma,
    load_snapshot,
    read_initial_conditions,
    read_initial_state,
    read_snapshot,
    write_snapshot,
)

__all__ = [
    "Snapshot",
    "kernel_gamma",
    "load_snapshot",
    "read_initial_conditions",
    "read_initial_state",
    "read_snapshot",
    "write_snapshot",
]
