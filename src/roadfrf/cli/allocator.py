"""The command's process keeps the memory it frees for the arrays that follow.

An estimate makes and drops thousands of temporary arrays of 0.1-30 MB
(spectra, a conjugate-gradient step's vectors). glibc's allocator serves
each from fresh pages of the kernel (``mmap``) and gives them back when
freed, so every one is faulted in anew: measured on a 1.27 km phone drive,
220 000 page faults and 0.8 s of system time for 1.1 s of arithmetic.
:func:`keep_freed_memory` raises the allocator's thresholds (``mallopt``)
so that such arrays come from, and return to, the process's own heap;
the peak memory is the same (freed memory is reused, not added to), and
memory above :data:`TRIM_BYTES` at the heap's top still goes back. The
command line owns its process and sets this once; the library, which runs
in its users' processes, does not.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import sys

__all__ = ["MMAP_THRESHOLD_BYTES", "TRIM_BYTES", "keep_freed_memory"]

#: Blocks at least this large still come from and go back to the kernel
#: (glibc's largest allowed threshold on 64-bit machines).
MMAP_THRESHOLD_BYTES = 32 * 1024 * 1024
#: Free memory at the heap's top above this goes back to the kernel.
TRIM_BYTES = 256 * 1024 * 1024
#: glibc's ``mallopt`` parameters.
_M_TRIM_THRESHOLD, _M_MMAP_THRESHOLD = -1, -3


def keep_freed_memory() -> bool:
    """Set glibc's mmap and trim thresholds for this process.

    Returns
    -------
    bool
        Whether both were set: ``False`` off Linux or on another C library,
        where nothing changes.
    """
    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
        mallopt = libc.mallopt
    except (OSError, AttributeError):  # not glibc: its own allocator, left alone
        return False
    mallopt.argtypes, mallopt.restype = (ctypes.c_int, ctypes.c_int), ctypes.c_int
    trimmed = mallopt(_M_TRIM_THRESHOLD, TRIM_BYTES)
    mapped = mallopt(_M_MMAP_THRESHOLD, MMAP_THRESHOLD_BYTES)
    return bool(trimmed and mapped)
