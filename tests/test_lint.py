"""ruff's lint and format checks are part of the suite: a finding fails the tests."""

import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _ruff(*args):
    return subprocess.run([sys.executable, "-m", "ruff", *args], cwd=ROOT, capture_output=True, text=True)


def test_ruff_lint():
    p = _ruff("check", ".")
    assert p.returncode == 0, p.stdout + p.stderr


def test_ruff_format():
    p = _ruff("format", "--check", ".")
    assert p.returncode == 0, p.stdout + p.stderr
