"""The kernels Python calls, compiled ahead of time, for this machine's CPU, into the kernel folder
(kernel_cache.py): the first time one is needed, it is built with every other kernel imported and not built yet,
into one extension module.

Loading even one of numba's cached kernels sets up numba's whole compiler first: its registries, and the SciPy BLAS
it checks for. That is half a second of every plan, although nothing is compiled. A kernel compiled ahead of time
(numba.pycc) is a plain extension module, imported in a millisecond. Its functions trust their arguments (a wrong
dtype crashes the process), so a call goes to one only when every argument is exactly of its declared type; any
other call, and every call where no C compiler is at hand (the failure is kept in the build's record, beside the
kernels), goes to numba's JIT, whose answers are the same.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import importlib.machinery
import importlib.util
import json
import os
import shutil
import sys
import tempfile
import threading
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
from numba import typeof, types
from numba.core import sigutils
from numba.extending import typeof_impl

from . import kernel_cache
from .errors import OutputError
from .files import write_file

_FLOATS = (float, int, np.floating, np.integer)
_INTEGERS = (int, np.integer)
_BOOLS = (bool, np.bool_)
_SUFFIX = importlib.machinery.EXTENSION_SUFFIXES[0]  # per interpreter: another may lack what this one has
_lock = threading.Lock()
_extensions: dict[Path, Any] = {}
_built: dict[str, tuple[Path, str] | None] = {}  # the builds' records, as last read (see _index)
_registry: list[Compiled] = []  # every kernel imported that is compiled ahead of time


class _Array(NamedTuple):
    dtype: np.dtype
    ndim: int
    contiguous: bool


def _kind(arg: types.Type) -> Any:
    """What an argument of this numba type must be for the compiled function: an _Array, else the Python types
    that convert."""
    if isinstance(arg, types.Array):
        return _Array(np.dtype(str(arg.dtype)), arg.ndim, arg.layout == "C")
    if isinstance(arg, types.Boolean):
        return _BOOLS
    if isinstance(arg, types.Integer):
        return _INTEGERS
    if isinstance(arg, types.Float):
        return _FLOATS
    raise TypeError(f"no ahead-of-time argument of type {arg}")


def _accepts(kinds: tuple, args: tuple) -> bool:
    if len(args) != len(kinds):
        return False
    for kind, value in zip(kinds, args):
        if isinstance(kind, _Array):
            if not (isinstance(value, np.ndarray) and value.dtype == kind.dtype and value.ndim == kind.ndim
                    and value.flags.aligned and (value.flags.c_contiguous or not kind.contiguous)):
                return False
        elif not isinstance(value, kind):
            return False
    return True


@dataclass(eq=False)
class Compiled:
    """A kernel with its ahead-of-time signatures. Called, it runs the compiled function whose argument types the
    call matches, else numba's JIT (`jit`); other kernels that call it are compiled against `jit`."""

    jit: Any
    signatures: tuple[str, ...]
    kinds: tuple[tuple, ...] = field(init=False)
    _functions: list[Callable] | None = field(default=None, init=False, repr=False)

    def __post_init__(self) -> None:
        self.kinds = tuple(tuple(_kind(a) for a in sigutils.normalize_signature(s)[0]) for s in self.signatures)

    @property
    def module(self) -> str:
        return self.jit.py_func.__module__

    def key(self, i: int) -> str:
        """What the records of the builds know signature i by."""
        return f"{self.module}.{self.jit.py_func.__name__}:{self.signatures[i]}"

    def symbol(self, i: int) -> str:
        """Signature i's function in its extension module."""
        return f"{self.module.replace('.', '_')}__{self.jit.py_func.__name__}_{i}"

    def __call__(self, *args: Any, **keywords: Any) -> Any:
        if keywords:
            return self.jit(*args, **keywords)
        functions = self._functions
        if functions is None:
            with _lock:
                functions = self._functions = _functions_of(self)
        for kinds, function in zip(self.kinds, functions):
            if _accepts(kinds, args):
                return function(*args)
        return self.jit(*args)


@typeof_impl.register(Compiled)
def _typeof_compiled(value: Compiled, context: Any) -> types.Type:
    return typeof(value.jit, context)


def ahead_of_time(*signatures: str) -> Callable[[Any], Compiled]:
    """Decorate a numba kernel (under its @njit) with the signatures (`return(arguments)`, numba's notation) it is
    compiled ahead of time for."""

    def wrap(jit: Any) -> Compiled:
        kernel = Compiled(jit, signatures)
        _registry.append(kernel)
        return kernel

    return wrap


def prepare() -> None:
    """Have every kernel imported compiled now (built where missing), not at its first call: for a loop that must
    answer in time, such as the simulated vehicle's (a build takes tens of seconds)."""
    with _lock:
        for kernel in _registry:
            if kernel._functions is None:
                kernel._functions = _functions_of(kernel)


@functools.cache
def _folder() -> Path | None:
    """Per numba, numpy and host CPU (the kernels use its instructions; a home folder may be shared by machines);
    None where it cannot be made, or where builds cannot be locked against each other (no fcntl: Windows)."""
    import numba
    from llvmlite import binding

    base = kernel_cache.folder()
    if base is None or sys.platform == "win32":
        return None
    cpu = binding.get_host_cpu_name()
    features = hashlib.blake2b(binding.get_host_cpu_features().flatten().encode(), digest_size=4).hexdigest()
    folder = base / f"aot-numba{numba.__version__}-numpy{np.__version__}-{cpu}-{features}"
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError:
        return None
    return folder


def _functions_of(kernel: Compiled) -> list[Callable]:
    """Its compiled functions, one per signature; built first, with every other kernel imported and not built yet,
    where missing; none where they cannot be had."""
    folder = _folder()
    if folder is None:
        return []
    keys = [kernel.key(i) for i in range(len(kernel.signatures))]
    try:
        if not _built or any(key not in _built for key in keys):
            _built.update(_index(folder))
        if any(key not in _built for key in keys):
            _built.update(_build_missing(folder))
        places = [_built.get(key) for key in keys]
        if None in places:
            return []
        return [getattr(_extension(path), symbol) for path, symbol in places]
    except (OSError, OutputError, ImportError, AttributeError):  # unwritable, damaged, or built against others
        return []


def _index(folder: Path) -> dict[str, tuple[Path, str] | None]:
    """Every kernel signature built for this interpreter: its extension file and symbol (None: its build failed)."""
    index: dict[str, tuple[Path, str] | None] = {}
    for record in folder.glob(f"*{_SUFFIX}.json"):
        with contextlib.suppress(OSError, ValueError, KeyError, TypeError):
            data = json.loads(record.read_text())
            extension = data["extension"]
            for key, symbol in data["kernels"].items():
                index[key] = None if extension is None else (folder / extension, symbol)
    return index


def _build_missing(folder: Path) -> dict[str, tuple[Path, str] | None]:
    import fcntl

    with open(folder / "build.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # another process building: wait for it, then build only what it did not
        index = _index(folder)
        missing = [(kernel, i) for kernel in _registry for i in range(len(kernel.signatures))
                   if kernel.key(i) not in index]
        if missing:
            _build(folder, missing)
            index = _index(folder)
    return index


def _extension(path: Path) -> Any:
    if path not in _extensions:
        spec = importlib.util.spec_from_file_location(path.name.split(".")[0], path)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        _extensions[path] = module
    return _extensions[path]


def _build(folder: Path, missing: list[tuple[Compiled, int]]) -> None:
    """One extension module for all of them (numba's runtime, compiled into each, takes the C compiler 3-4 s), and
    its record, written last; a failure is recorded too (why: in `failed`), so that it is not tried again."""
    keys = sorted(kernel.key(i) for kernel, i in missing)
    name = "aot_" + hashlib.blake2b("\n".join(keys).encode(), digest_size=8).hexdigest()
    work = Path(tempfile.mkdtemp(dir=folder, prefix=f"{name}."))
    record: dict[str, Any] = {"extension": None, "kernels": {kernel.key(i): kernel.symbol(i) for kernel, i in missing}}
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # pycc is pending deprecation in numba; distutils is deprecated
            from numba.pycc import CC

            cc = CC(name)
            cc.output_dir = str(work)
            cc.target_cpu = "host"
            for kernel, i in missing:
                cc.export(kernel.symbol(i), kernel.signatures[i])(kernel.jit.py_func)
            cc.compile()
        os.replace(next(work.glob(f"{name}*")), folder / f"{name}{_SUFFIX}")
        record["extension"] = f"{name}{_SUFFIX}"
    except Exception as exc:  # no C compiler, a linker that fails, a kernel pycc cannot take: numba's JIT serves
        record["failed"] = f"{type(exc).__name__}: {exc}"
    finally:
        with contextlib.suppress(OSError):
            shutil.rmtree(work)
    write_file(folder / f"{name}{_SUFFIX}.json", lambda path: path.write_text(json.dumps(record, indent=1)))
