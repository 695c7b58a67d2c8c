"""The kernels Python calls, compiled ahead of time: an extension module per source module, built the first time
one of its kernels is needed, for this machine's CPU, into the kernel folder (kernel_cache.py).

Loading even one of numba's cached kernels sets up numba's whole compiler first: its registries, and the SciPy BLAS
it checks for. That is half a second of every plan, although nothing is compiled. A kernel compiled ahead of time
(numba.pycc) is a plain extension module, imported in a millisecond. Its functions trust their arguments (a wrong
dtype crashes the process), so a call goes to one only when every argument is exactly of its declared type; any
other call, and every call where no C compiler is at hand (the failure is kept beside the kernels, in
`<extension>.failed`), goes to numba's JIT, whose answers are the same.
"""

from __future__ import annotations

import contextlib
import importlib.machinery
import importlib.util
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

_FLOATS = (float, int, np.floating, np.integer)
_INTEGERS = (int, np.integer)
_BOOLS = (bool, np.bool_)
_lock = threading.Lock()
_libraries: dict[str, Any] = {}  # module → its loaded extension, or None where it cannot be had
_registry: dict[str, list[Compiled]] = {}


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

    @property
    def name(self) -> str:
        return self.jit.py_func.__name__

    def exported(self, i: int) -> str:
        return f"{self.name}_{i}"

    def __call__(self, *args: Any, **keywords: Any) -> Any:
        if keywords:
            return self.jit(*args, **keywords)
        functions = self._functions
        if functions is None:
            library = _library(self.module)
            functions = self._functions = [] if library is None else [
                getattr(library, self.exported(i)) for i in range(len(self.signatures))]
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
        _registry.setdefault(kernel.module, []).append(kernel)
        return kernel

    return wrap


def kernels(module: str) -> tuple[Compiled, ...]:
    """The kernels of an imported module that are compiled ahead of time."""
    return tuple(_registry.get(module, ()))


def _folder() -> Path | None:
    """Per numba, numpy and host CPU (the kernels use its instructions; a home folder may be shared by machines)."""
    import hashlib

    import numba
    from llvmlite import binding

    base = kernel_cache.folder()
    if base is None:
        return None
    cpu = binding.get_host_cpu_name()
    features = hashlib.blake2b(binding.get_host_cpu_features().flatten().encode(), digest_size=4).hexdigest()
    return base / f"aot-numba{numba.__version__}-numpy{np.__version__}-{cpu}-{features}"


def _name(module: str) -> str:
    return "aot_" + module.replace(".", "_")


def _library(module: str) -> Any:
    with _lock:
        if module not in _libraries:
            _libraries[module] = _load_or_build(module)
        return _libraries[module]


def _load_or_build(module: str) -> Any:
    folder = _folder()
    if folder is None or sys.platform == "win32":
        return None
    name = _name(module)
    suffix = importlib.machinery.EXTENSION_SUFFIXES[0]
    built = folder / f"{name}{suffix}"
    failed = folder / f"{built.name}.failed"  # per interpreter: another may lack what this one has
    try:
        folder.mkdir(parents=True, exist_ok=True)
        import fcntl

        with open(folder / f"{name}.lock", "w") as lock:
            fcntl.flock(lock, fcntl.LOCK_EX)  # another process building the same module: wait for it
            if not built.exists() and not failed.exists():
                _build(module, name, folder, built, failed)
    except OSError:
        return None
    if not built.exists():
        return None
    spec = importlib.util.spec_from_file_location(name, built)
    library = importlib.util.module_from_spec(spec)
    try:
        spec.loader.exec_module(library)
    except ImportError:  # damaged, or built against other libraries than these: the JIT serves
        return None
    return library


def _build(module: str, name: str, folder: Path, built: Path, failed: Path) -> None:
    work = Path(tempfile.mkdtemp(dir=folder, prefix=f"{name}."))
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # pycc is pending deprecation in numba; distutils is deprecated
            from numba.pycc import CC

            cc = CC(name)
            cc.output_dir = str(work)
            cc.target_cpu = "host"
            for kernel in kernels(module):
                for i, signature in enumerate(kernel.signatures):
                    cc.export(kernel.exported(i), signature)(kernel.jit.py_func)
            cc.compile()
        os.replace(next(work.glob(f"{name}*")), built)
    except Exception as exc:  # no C compiler, a linker that fails, a kernel pycc cannot take: numba's JIT serves
        partial = failed.with_suffix(".partial")
        partial.write_text(f"{type(exc).__name__}: {exc}\n")
        os.replace(partial, failed)
    finally:
        with contextlib.suppress(OSError):
            shutil.rmtree(work)
