"""Compilation settings shared by the numba kernels.

FASTMATH: the LLVM fast-math flags of the pair loops and list builds, without nnan/ninf, so
that NaNs survive to the health checks and inf bounds the h bisection.

Known limitation (numba 0.68; cf. numba issue 10617): a ``parallel=True`` function loaded from
numba's cache is optimised differently from the same function freshly compiled, and with
"reassoc" (which lets the pair loops' sums vectorise) the two round differently (measured:
about 1e-15 relative in the accelerations). So a run resumed from a checkpoint continues bit
for bit when both runs use the same compiled code (any run after the first on a machine loads
it from the cache); only a run killed while it compiled the kernels itself, and resumed with
the cached code, continues at round-off level instead. Measured: dropping "contract" makes
fresh and cached code agree bit for bit in global steps, at ~7% of the density and force loops'
speed, but not the block-step force loop (individual steps); dropping "reassoc" instead
makes a global step ~60% slower (the pair loops' sums no longer vectorise).

Index wraparound: numba wraps every load through a signed index that LLVM cannot prove
non-negative (``idx[k]`` with k from ``range(span[a, 0], span[a, 1])``, ``x[b]`` with b read
from an int32 list: a test and an add each). A scalar loop that walks a list therefore takes it
as a view indexed by ``range(len)`` and reads its entries as ``np.uint32`` (lists hold int32, N <
2**31; mix them with int64 only, never uint64, which numba would promote to float64): a bare
list-walking sum 7x faster, ``mark_touched`` 4-6x, the density pass 13%. Not in a loop that
vectorises with gathers: there 32-bit signed indices are what the gather takes, unsigned ones
cost 64-bit index gathers (measured 25% slower in a block-step pair loop; the pair loops now
read their neighbours from int64 scratch that the scalar loop before them fills). In
``lucy.physics.hydro.forces._near`` the list is an unsigned view indexed from span[a, 0] (the index
wrapped, the entries not): a view of a's list there, signed or not, keeps the force loop after
it (inlined in the same function) from vectorising (1.4x slower, 64^3), as did a loop over the
axes in ``needs_wrap`` before it; the density walks them unsigned through its ``_stage``
(``lucy.physics.hydro.forces.compact``), and ``assign_steps`` and ``block_impulses`` read the block
steps' short lists (which ``block_pairs`` writes) through an unsigned view.
"""

from __future__ import annotations

from numba import njit

FASTMATH = {"nsz", "arcp", "contract", "afn", "reassoc"}


# -- inline helpers shared by the compiled loops -------------------------------------------
@njit(cache=True, inline="always")
def index_parts(touched, threads, work):
    """How many ranges of particle indices ``touched`` (ascending) is split into: one a thread,
    each with at least 4096 units of ``work`` (one range when there is none)."""
    return max(1, min(threads, work // 4096)) if touched.shape[0] else 1


@njit(cache=True, inline="always")
def index_range(touched, part, parts):
    """(first, end) positions in ``touched`` and the particle indices [lo, hi) of range ``part``
    of ``parts``: a thread that owns the range may write those particles' sums alone."""
    nt = touched.shape[0]
    first = part * nt // parts
    end = (part + 1) * nt // parts
    lo = touched[first] if nt else 0
    hi = touched[end] if part + 1 < parts else 1 << 62
    return first, end, lo, hi
