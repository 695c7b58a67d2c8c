"""Atomic output: a reader sees a folder's complete old set of files or its complete new set, never a mix.

A folder is committed as a whole: the new set is written into a hidden sibling folder, the files the new set
keeps are hard-linked into it, and the two folders are exchanged in one `renameat2(RENAME_EXCHANGE)` call. A run
killed while writing leaves at most that hidden sibling, which the next write into the same folder removes.
"""

from __future__ import annotations

import ctypes
import errno
import json
import os
import re
import shutil
import stat
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

from .errors import InputFileError, OutputError
from .interrupts import checkpoint, wrote

STAGING = ".glidermission-"
_AT_FDCWD = -100
_RENAME_EXCHANGE = 2


def _keep_all(name: str) -> bool:
    return True


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _sweep(target: Path) -> None:
    """Remove what runs killed while writing `target` left beside it (their process is gone)."""
    for left in target.parent.glob(f".{target.name}{STAGING}*"):
        pid = left.name[len(target.name) + len(STAGING) + 1:].split("-")[0]
        if pid.isdigit() and not _alive(int(pid)):
            if left.is_dir() and not left.is_symlink():
                shutil.rmtree(left, ignore_errors=True)
            else:
                left.unlink(missing_ok=True)


def check_folder(folder: Path, option: str = "--out") -> Path:
    """Refuse, before any work, a folder that cannot be committed; say what to give instead."""
    folder = Path(folder).absolute()
    if folder.exists() and not folder.is_dir():
        raise OutputError(f"{option} {folder} is a file, not a folder; give a folder name such as out/")
    if folder == Path.cwd() or folder in Path.cwd().parents:
        raise OutputError(f"{option} {folder} is the folder you are in (or holds it); an output folder is replaced as "
                          "a whole when written, so give a subfolder such as out/")
    return _writable(folder, option)


def _writable(folder: Path, option: str) -> Path:
    """A folder that can be written in, or created."""
    if folder.exists() and (not os.access(folder, os.W_OK | os.X_OK) or not folder.stat().st_mode & 0o222):
        raise OutputError(f"{option} {folder} is read-only; give a folder you can write to")
    parent = folder.parent
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir() or not os.access(parent, os.W_OK | os.X_OK):
        raise OutputError(f"{option} {folder}: cannot create it or replace it in {parent} (not writable); give a "
                          "folder under one you can write to")
    return folder


def check_file(path: Path, option: str = "--out") -> Path:
    """Refuse, before any work, an output file name that cannot be written."""
    path = Path(path).absolute()
    if path.is_dir():
        raise OutputError(f"{option} {path} is a folder; give a file name such as {path / 'grid.nc'}")
    if path.exists() and not path.is_file():
        raise OutputError(f"{option} {path} is not a regular file; give a file name such as grid.nc")
    _writable(path.parent, option)  # a single file is written beside the others: the folder you are in will do
    return path


def _exchange(a: Path, b: Path) -> bool:
    """Swap two paths atomically; False where the system or file system cannot."""
    try:
        renameat2 = ctypes.CDLL(None, use_errno=True).renameat2
    except (AttributeError, OSError):
        return False
    renameat2.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    if renameat2(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE) == 0:
        return True
    code = ctypes.get_errno()
    if code in (errno.EINVAL, errno.ENOSYS, errno.ENOTSUP):
        return False
    raise OSError(code, os.strerror(code), str(b))


def _link_tree(source: Path, target: Path) -> None:
    """Carry a kept entry into the new set without copying its bytes where the file system allows."""
    def link(src: str, dst: str) -> None:
        try:
            os.link(src, dst)
        except OSError:
            shutil.copy2(src, dst)

    if source.is_symlink():
        os.symlink(os.readlink(source), target)
    elif source.is_dir():
        shutil.copytree(source, target, symlinks=True, copy_function=link)
    else:
        link(str(source), str(target))


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_all(folder: Path, jobs: list[tuple[str, Callable[[Path], Any]]],
              keep: Callable[[str], bool] = _keep_all) -> list[Path]:
    """Commit a new set of files into `folder`: the jobs' files, plus the old entries `keep` accepts.

    Entries of the old folder that `keep` refuses (outputs of an earlier run that this one did not rewrite) are
    gone after the commit. Raises OutputError with one line when the folder cannot be written.
    """
    given, folder = Path(folder), check_folder(folder)
    if folder.is_symlink():
        folder = folder.resolve()
    try:
        folder.parent.mkdir(parents=True, exist_ok=True)
        _sweep(folder)
        stage = Path(tempfile.mkdtemp(prefix=f".{folder.name}{STAGING}{os.getpid()}-", dir=folder.parent))
    except OSError as exc:
        raise OutputError(f"cannot write into {folder}: {exc.strerror or exc}") from None
    try:
        names = {name for name, _ in jobs}
        os.chmod(stage, stat.S_IMODE(folder.stat().st_mode) if folder.is_dir() else 0o777 & ~_umask())
        for name, job in jobs:
            job(stage / name)
        checkpoint()  # a Ctrl-C during the run: nothing is committed
        if folder.is_dir():
            for entry in folder.iterdir():  # the old entries kept, as they are now that the set is written
                if entry.name not in names and keep(entry.name):
                    _link_tree(entry, stage / entry.name)
            if _exchange(stage, folder):
                old = stage
            else:
                aside = Path(tempfile.mkdtemp(prefix=f".{folder.name}{STAGING}{os.getpid()}-", dir=folder.parent))
                os.rename(folder, aside / "old")
                os.rename(stage, folder)
                stage, old = aside, aside / "old"
            for entry in old.iterdir():  # what came in meanwhile (a user's file written during the run) stays too
                if entry.name not in names and keep(entry.name) and not os.path.lexists(folder / entry.name):
                    os.rename(entry, folder / entry.name)
        else:
            os.rename(stage, folder)
    except OSError as exc:
        raise OutputError(f"cannot write into {folder}: {exc.strerror or exc}; nothing was changed") from None
    finally:
        if stage.exists():
            shutil.rmtree(stage, ignore_errors=True)
    wrote(given)
    return [given / name for name, _ in jobs]


def write_into(folder: Path, jobs: list[tuple[str, Callable[[Path], None]]]) -> None:
    """A subfolder of a set being committed (it is new, inside the hidden staging folder)."""
    folder.mkdir()
    for name, job in jobs:
        job(folder / name)


def write_file(path: Path, job: Callable[[Path], None]) -> Path:
    """Replace one file atomically (a temporary name beside it, then one rename)."""
    given, path = Path(path), check_file(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        _sweep(path)
        fd, name = tempfile.mkstemp(prefix=f".{path.name}{STAGING}{os.getpid()}-", dir=path.parent)
        os.close(fd)
    except OSError as exc:
        raise OutputError(f"cannot write {path}: {exc.strerror or exc}") from None
    tmp = Path(name)
    try:
        os.chmod(tmp, 0o666 & ~_umask())
        job(tmp)
        os.replace(tmp, path)
    except OSError as exc:
        raise OutputError(f"cannot write {path}: {exc.strerror or exc}; nothing was changed") from None
    finally:
        tmp.unlink(missing_ok=True)
    return given


_NUMBER_LIST = re.compile(r"\[\s*([-+0-9.eE,\s]*?)\s*\]")


def _no_constant(name: str) -> float:
    raise ValueError(f"{name} is not a number: this file was not written by glidermission")


MB = 1 << 20


def read_text(path: Path, limit: int, what: str) -> str:
    """A file of ours read whole as UTF-8, refused before it is read when it is not a regular file or is larger
    than any `what` this tool writes (a device, a pipe or a runaway file would be read into memory for ever).
    FileNotFoundError and decoding errors are left to the caller's own message."""
    path = Path(path)
    info = path.stat()
    if not stat.S_ISREG(info.st_mode):
        raise InputFileError(f"{path}: not a regular file (a device, a pipe or a folder); give the {what} itself")
    if info.st_size > limit:
        raise InputFileError(f"{path}: {info.st_size:,} bytes, more than a {what} can be ({limit // MB} MB at "
                             "most); is it the right file?")
    with open(path, "rb") as f:
        data = f.read(limit + 1)
    if len(data) > limit:
        raise InputFileError(f"{path}: still growing past {limit // MB} MB, more than a {what} can be")
    return data.decode("utf-8")


def loads(text: str) -> object:
    """JSON as `dumps` writes it: NaN and Infinity (which Python's json would take) are refused."""
    return json.loads(text, parse_constant=_no_constant)


def dumps(obj: object) -> str:
    """Indented JSON with lists of numbers kept on one line, so that long paths stay readable."""
    text = json.dumps(obj, indent=1, allow_nan=False)
    return _NUMBER_LIST.sub(lambda m: "[" + ", ".join(p.strip() for p in m.group(1).split(",") if p.strip()) + "]",
                            text)
