"""The random stream of the compiled kernels: SplitMix64.

The planner's simulated episodes (:mod:`rliac.explore.planner`) and the online random
forest's trees (:mod:`rliac.explore.learner`) draw their random numbers inside numba
kernels from SplitMix64 (Steele, Lea and Flood, "Fast splittable pseudorandom number
generators", OOPSLA 2014; the constants of Vigna's ``splitmix64.c``): a 64-bit state
advanced by the golden-ratio increment and a bijective mix of the new state as the
output.  Each kernel seeds its own state from an explicit seed, so a stream is a pure
function of that seed.

:func:`splitmix64` is compiled inline into the kernels that call it (numba's
``inline="always"``), so a draw costs a few integer instructions and no call.
"""

from __future__ import annotations

import numba
import numpy as np

__all__ = ["GOLDEN", "MIX1", "MIX2", "splitmix64"]

GOLDEN = np.uint64(0x9E3779B97F4A7C15)
"""The state increment, ``2**64 / phi`` rounded to an odd number."""
MIX1 = np.uint64(0xBF58476D1CE4E5B9)
MIX2 = np.uint64(0x94D049BB133111EB)
"""The multipliers of the output mix."""

_S30 = np.uint64(30)
_S27 = np.uint64(27)
_S31 = np.uint64(31)


@numba.njit(cache=True, nogil=True, inline="always")
def splitmix64(state):
    """One step of SplitMix64: ``(new_state, output)``, both ``uint64``.

    >>> state, z = splitmix64(np.uint64(0))
    >>> hex(z)
    '0xe220a8397b1dcdaf'
    """
    state = state + GOLDEN
    z = state
    z = (z ^ (z >> _S30)) * MIX1
    z = (z ^ (z >> _S27)) * MIX2
    return state, z ^ (z >> _S31)
