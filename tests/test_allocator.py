"""The command line's process keeps freed memory for the next arrays (glibc's thresholds)."""

from __future__ import annotations

import ctypes.util
import subprocess
import sys

import pytest

from roadfrf.cli.allocator import keep_freed_memory


@pytest.mark.skipif(
    not sys.platform.startswith("linux") or ctypes.util.find_library("c") is None,
    reason="mallopt is glibc's, on Linux",
)
def test_the_thresholds_are_set_on_glibc():
    # in a child: the setting is for the whole process, and this one runs the tests
    code = "from roadfrf.cli.allocator import keep_freed_memory; print(keep_freed_memory())"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "True"


def test_elsewhere_nothing_changes(monkeypatch):
    monkeypatch.setattr(sys, "platform", "darwin")
    assert keep_freed_memory() is False
