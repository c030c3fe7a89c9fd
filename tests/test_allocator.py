"""The command line's process keeps freed memory for the next arrays (glibc's thresholds)."""

from __future__ import annotations

import platform
import subprocess
import sys

import pytest

from roadfrf.cli.allocator import keep_freed_memory


@pytest.mark.skipif(
    not sys.platform.startswith("linux") or platform.libc_ver()[0] != "glibc",
    reason="the thresholds are glibc's mallopt; this C library is another",
)
def test_the_thresholds_are_set_on_glibc():
    # in a child: the setting is for the whole process, and this one runs the tests
    code = "from roadfrf.cli.allocator import keep_freed_memory; print(keep_freed_memory())"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "True"


def test_elsewhere_nothing_changes(monkeypatch):
    monkeypatch.setattr(sys, "platform", "darwin")
    assert keep_freed_memory() is False
