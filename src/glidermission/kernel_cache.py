"""Where numba keeps the compiled kernels: one folder per content of the sources.

numba checks a cached kernel only against the time stamp and size of the file it is written in. A kernel that
calls a kernel of another file keeps the old one compiled in after that file changes, and a release installed over
another (wheels carry fixed time stamps; the cache files stay behind) can keep them all: results silently from old
code. Keyed by the sources' content, every change compiles afresh.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import shutil
from pathlib import Path

KEEP = 4  # folders of other sources kept beside the current one (other checkouts or installs may use them)


def _digest(package: Path) -> str:
    digest = hashlib.blake2b(digest_size=8)
    for path in sorted(package.rglob("*.py")):
        digest.update(path.relative_to(package).as_posix().encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()


_folder: Path | None = None


def use_kernel_cache() -> None:
    """Make this version's folder and point numba at it, before numba is imported (a NUMBA_CACHE_DIR of the user's
    own wins); where the cache folder cannot be written, numba keeps its own default."""
    global _folder
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "glidermission" / "kernels"
    folder = base / _digest(Path(__file__).parent)
    try:
        folder.mkdir(parents=True)
    except FileExistsError:  # made before, or by a process starting beside this one
        pass
    except OSError:
        return
    else:
        older = sorted((p for p in base.iterdir() if p.is_dir() and p != folder), key=lambda p: p.stat().st_mtime)
        for stale in older[:-KEEP]:
            with contextlib.suppress(OSError):
                shutil.rmtree(stale)
    if not os.access(folder, os.W_OK):
        return
    _folder = folder
    os.environ.setdefault("NUMBA_CACHE_DIR", str(folder))


def folder() -> Path | None:
    """This version's folder (also for the kernels compiled ahead of time), None where it cannot be written."""
    return _folder
