"""The one place that sets numba's options: cached compilation, no fastmath (bit-reproducible)."""

from numba import njit, vectorize

__all__ = ["jit", "ufunc"]


def jit(fn):
    """``numba.njit(cache=True)``: scalar and array kernels used by the analytic model and the DEM."""
    return njit(cache=True, fastmath=False)(fn)


def ufunc(signature):
    """A numba ufunc: one scalar implementation, callable on numpy arrays and from jitted kernels."""
    return vectorize([signature], cache=True)
