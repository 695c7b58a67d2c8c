"""The compiled kernels' cache is keyed by the sources' content: a change in any file (a callee numba's own check
misses) gets a folder of its own; the same sources share one; a NUMBA_CACHE_DIR of the user's own is kept."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import glidermission

PACKAGE = Path(glidermission.__file__).parent


def cache_dir(root: Path, cache: Path, **extra: str) -> str:
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env.update(PYTHONPATH=str(root), XDG_CACHE_HOME=str(cache), **extra)
    probe = "import os, glidermission; print(glidermission.__file__); print(os.environ['NUMBA_CACHE_DIR'])"
    out = subprocess.run([sys.executable, "-c", probe], env=env, capture_output=True, text=True, check=True,
                         timeout=60).stdout.split()
    assert out[0] == str(root / "glidermission" / "__init__.py")  # the copy, not the installed package
    return out[1]


def test_a_changed_source_file_gets_its_own_kernel_folder(tmp_path):
    ignore = shutil.ignore_patterns("__pycache__")
    same, changed = tmp_path / "same", tmp_path / "changed"
    shutil.copytree(PACKAGE, same / "glidermission", ignore=ignore)
    shutil.copytree(PACKAGE, changed / "glidermission", ignore=ignore)
    callee = changed / "glidermission" / "plan" / "front_scheme.py"  # a callee: its caller's file is unchanged
    callee.write_text(callee.read_text() + "\n", encoding="utf-8")
    cache = tmp_path / "cache"
    first, again, other = cache_dir(same, cache), cache_dir(same, cache), cache_dir(changed, cache)
    assert first == again and first != other
    assert Path(first).parent == Path(other).parent == cache / "glidermission" / "kernels"
    assert Path(first).is_dir() and Path(other).is_dir()
    mine = str(tmp_path / "mine")
    assert cache_dir(same, cache, NUMBA_CACHE_DIR=mine) == mine
