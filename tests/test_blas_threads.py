"""One BLAS thread while the engine evaluates (mops.core.blas): every loaded BLAS limited inside the context and
restored after, the libraries found again when the process loads a shared object."""

from __future__ import annotations

import ctypes
import subprocess

import numpy as np
from threadpoolctl import threadpool_info, threadpool_limits

from mops.core import blas


def _blas_threads() -> list[int]:
    return [lib["num_threads"] for lib in threadpool_info() if lib["user_api"] == "blas"]


def test_every_loaded_blas_has_one_thread_inside_and_its_own_count_after():
    np.dot(np.ones((4, 4)), np.ones((4, 4)))  # numpy's BLAS loaded
    with blas.single_threaded_blas():  # the libraries found (and kept) at the suite's one thread
        pass
    with threadpool_limits(limits=2, user_api="blas"):  # the suite's OPENBLAS_NUM_THREADS=1 raised
        before = _blas_threads()  # (an OpenBLAS built for one thread, as scs's, stays at 1)
        assert 2 in before
        with blas.single_threaded_blas():
            assert _blas_threads() == [1] * len(before)
        assert _blas_threads() == before


def test_the_libraries_are_found_again_when_a_shared_object_is_loaded(tmp_path):
    with blas.single_threaded_blas():
        pass
    kept = blas._controller()
    assert blas._controller() is kept  # nothing loaded: the libraries found before
    source, lib = tmp_path / "late.c", tmp_path / "liblate.so"
    source.write_text("int late(void) { return 7; }\n")
    subprocess.run(["gcc", "-shared", "-fPIC", "-o", str(lib), str(source)], check=True)
    loaded = blas._loaded_objects()
    assert ctypes.CDLL(str(lib)).late() == 7
    assert blas._loaded_objects() == loaded + 1
    assert blas._controller() is not kept
