"""Small linear algebra on one BLAS thread.

A fit of a few parameters or a solve per frequency bin hands the BLAS
library vectors and matrices of a few elements; a multithreaded BLAS then
wakes its threads for each call, and on a machine whose cores are busy
they wait for each other far longer than the arithmetic takes (measured:
the one-channel noise fit of a phone drive 11 times slower beside two
numpy jobs). :func:`one_blas_thread` runs such parts on one thread with
threadpoolctl (the ``threads`` extra) and restores the library's setting
after; without threadpoolctl it changes nothing. Inside such a context a
nested one changes nothing either, so a loop of small fits can hold one
context around the loop rather than one per fit (each finds the loaded
libraries anew, about 3 ms).
"""

from __future__ import annotations

from contextlib import AbstractContextManager, contextmanager, nullcontext

__all__ = ["one_blas_thread"]

#: How many :func:`one_blas_thread` contexts are open in this process.
_open = [0]


@contextmanager
def _limited():
    """``threadpoolctl.threadpool_limits(1, user_api="blas")``, counted in :data:`_open`."""
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=1, user_api="blas"):
        _open[0] += 1
        try:
            yield
        finally:
            _open[0] -= 1


def one_blas_thread() -> AbstractContextManager:
    """A context in which the BLAS library runs on one thread.

    Returns
    -------
    contextlib.AbstractContextManager
        ``threadpoolctl.threadpool_limits(1, user_api="blas")``, or a context
        that does nothing when threadpoolctl is not installed or when an
        enclosing context has already limited the threads.
    """
    if _open[0]:
        return nullcontext()
    try:
        import threadpoolctl  # noqa: F401
    except ImportError:  # the extra is optional: the BLAS keeps its own setting
        return nullcontext()
    return _limited()
