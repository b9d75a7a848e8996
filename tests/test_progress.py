"""Progress bars: drawn on a terminal, silent on a pipe or file and with ``--quiet``."""

from __future__ import annotations

import fcntl
import os
import pty
import struct
import subprocess
import sys
import termios

_BAR = """
import sys
from vigil.progress import bar
with bar(7, "replay", quiet=sys.argv[1] == "quiet") as b:
    for _ in range(7):
        b.update()
"""


def stderr_of(mode: str, terminal: bool) -> str:
    """The stderr of a 7-step bar, written to a pseudo-terminal or to a pipe."""
    if not terminal:
        out = subprocess.run(
            [sys.executable, "-c", _BAR, mode],
            check=False,
            capture_output=True,
            text=True,
            timeout=60,
        )
        assert out.returncode == 0, out.stderr
        return out.stderr
    leader, follower = pty.openpty()
    # a terminal 24 rows by 80 columns, like a person's (a new pty has no size)
    fcntl.ioctl(follower, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 80, 0, 0))
    try:
        proc = subprocess.run(
            [sys.executable, "-c", _BAR, mode],
            stdout=subprocess.DEVNULL,
            stderr=follower,
            timeout=60,
            check=True,
        )
        assert proc.returncode == 0
        os.close(follower)
        follower = -1
        chunks = []
        while True:
            try:
                chunk = os.read(leader, 4096)
            except OSError:  # EIO: the terminal has no writer left
                break
            if not chunk:
                break
            chunks.append(chunk)
        return b"".join(chunks).decode(errors="replace")
    finally:
        os.close(leader)
        if follower >= 0:
            os.close(follower)


def test_a_terminal_shows_the_bar_to_its_end():
    text = stderr_of("loud", terminal=True)
    assert "replay" in text and "7/7" in text, repr(text)


def test_quiet_silences_the_bar_even_on_a_terminal():
    assert stderr_of("quiet", terminal=True) == ""


def test_a_pipe_gets_no_bar():
    assert stderr_of("loud", terminal=False) == ""
