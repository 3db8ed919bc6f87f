"""Compilation of the hot numeric kernels with numba (loops over particles and percepts that
numpy would run as dozens of small array passes), cached on disk between runs.

Without numba, or with `GOALIE_JIT=0` in the environment, the kernels run as plain Python:
same results, much slower. Tests compare the compiled kernels with the numpy reference
implementations they replace on the hot path."""

from __future__ import annotations

import os
from collections.abc import Callable
from typing import Any, TypeVar, cast

F = TypeVar("F", bound=Callable[..., Any])


def _numba() -> Any:
    if os.environ.get("GOALIE_JIT", "1") == "0":
        return None
    try:
        import numba
    except ImportError:
        return None
    return numba


_NUMBA = _numba()
ENABLED = _NUMBA is not None
"""Whether kernels are compiled."""


def njit(fn: F) -> F:
    """Compile `fn` in nopython mode (cached on disk), or return it unchanged without numba."""
    if _NUMBA is None:
        return fn
    return cast(F, _NUMBA.njit(cache=True, nogil=True)(fn))
