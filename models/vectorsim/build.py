"""Compiling the vectorised simulator with the machine's gcc: targets, flags, the cache.

Every build uses :data:`COMMON_FLAGS`: ``-ffp-contract=off`` (no fused multiply-add: each C operation
is one IEEE operation, as in the scalar compiled path) and no ``-ffast-math`` (so no reassociation, no
finite-math or reciprocal shortcuts); ``-fno-math-errno`` changes no value. The instruction set is the
:class:`Target`'s, by default the widest the host runs: ``avx512`` (vectors of 8 doubles), ``avx2`` (4),
``sse2`` (2, every x86-64 host), ``generic`` (vectors of 2 in portable C that gcc lowers to what the
machine has; any host). The library is cached in the cache folder under a name derived from the source, the flags
and the compiler version, so each host kind and flag set has its own.
"""

from __future__ import annotations

import ctypes
import functools
import hashlib
import os
import platform
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

__all__ = ["Target", "TARGETS", "COMMON_FLAGS", "host_targets", "default_target", "Build", "build"]

COMMON_FLAGS = ("-O2", "-ffp-contract=off", "-fno-math-errno")


@dataclass(frozen=True)
class Target:
    """An instruction set: gcc flags, the bytes of one vector register and the predefined macros a host's
    ``-march=native`` must show for it."""

    name: str
    flags: tuple[str, ...]
    vector_bytes: int
    macros: tuple[str, ...]

    @property
    def lanes(self) -> int:
        """Doubles per vector instruction."""
        return self.vector_bytes // 8


TARGETS = {t.name: t for t in (
    Target("avx512", ("-mavx512f", "-mavx512dq", "-mprefer-vector-width=512"), 64, ("__AVX512F__", "__AVX512DQ__")),
    Target("avx2", ("-mavx2", "-mprefer-vector-width=256"), 32, ("__AVX2__",)),
    Target("sse2", (), 16, ("__SSE2__", "__x86_64__")),
    Target("generic", (), 16, ()),
)}


@functools.cache
def _native_macros() -> frozenset[str]:
    out = subprocess.run(["gcc", "-march=native", "-dM", "-E", "-x", "c", os.devnull], check=True,
                         capture_output=True, text=True).stdout
    return frozenset(line.split()[1] for line in out.splitlines() if line.startswith("#define "))


def host_targets() -> list[str]:
    """The targets this host runs (gcc's ``-march=native`` macros), widest first; ``generic`` runs anywhere."""
    if platform.machine() not in ("x86_64", "AMD64"):
        return ["generic"]
    macros = _native_macros()
    return [n for n, t in TARGETS.items() if all(m in macros for m in t.macros)]


def default_target() -> str:
    """The widest target the host runs (vector math of another width differs in the last bits: about 1e-12
    of a landing's signals, docs/stack.md)."""
    return host_targets()[0]


@functools.cache
def _gcc_version() -> str:
    return subprocess.run(["gcc", "-dumpfullversion"], check=True, capture_output=True, text=True).stdout.strip()


@dataclass(frozen=True)
class Build:
    """A compiled simulator: the loaded library, its file and its compiler flags."""

    library: ctypes.CDLL
    path: Path
    flags: tuple[str, ...]

    @property
    def lanes(self) -> int:
        """Samples per block: the doubles of the vector type the code was compiled for."""
        return int(self.library.mops_lanes())

    @property
    def isa(self) -> str:
        """The instruction set the compiler saw (``avx512``, ``avx2``, ``sse2`` or ``generic``)."""
        fn = self.library.mops_isa
        fn.restype = ctypes.c_char_p
        return fn().decode()


def build(source: str, cache_dir: Path, target: Target, libs: tuple[str, ...], prefix: str = "mops_vsim") -> Build:
    """``source`` compiled for ``target`` into ``cache_dir`` unless cached there, and loaded."""
    flags = (*COMMON_FLAGS, *target.flags)
    key = hashlib.sha256("\x00".join([source, *flags, *libs, _gcc_version()]).encode()).hexdigest()[:20]
    so = Path(cache_dir) / f"{prefix}_{target.name}_{key}.so"
    if not so.exists():
        so.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory(dir=so.parent) as tmp:
            c_file, tmp_so = Path(tmp) / "sim.c", Path(tmp) / so.name
            c_file.write_text(source)
            run = subprocess.run(["gcc", *flags, "-fPIC", "-shared", str(c_file), "-o", str(tmp_so), *libs],
                                 capture_output=True, text=True)
            if run.returncode != 0:
                raise RuntimeError(f"gcc failed on the vectorised simulator:\n{run.stderr[-4000:]}")
            os.replace(tmp_so, so)  # atomic: a parallel builder never sees a half-written library
    return Build(ctypes.CDLL(str(so)), so, flags)
