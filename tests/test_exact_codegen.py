"""IPOPT's NLP as compiled C gives the bits of CasADi's virtual machine; the library is built once and cached."""

import logging

import numpy as np
import pytest

from harness.trajectory.loop import closed_loop
from optimizers.exact import codegen, transcription

SERIES = ("state", "control", "objective", "iterations", "success", "reference_objective", "reference_success")

needs_compiler = pytest.mark.skipif(codegen.compiler() is None, reason="no C compiler on this machine")


def _loops(monkeypatch, compiled: bool):
    """An IPOPT closed loop among zones, and a metaheuristic one with IPOPT's reference, built afresh."""
    monkeypatch.setenv("BEETLEBENCH_CODEGEN", "1" if compiled else "0")
    monkeypatch.setattr(transcription, "_BUILT", {})
    return (closed_loop("IPOPT-NMPC", "posture3", seeds=(0,), duration=40),
            closed_loop("PSO", "posture4", seeds=(0, 1), duration=6, iterations=10, pop_size=10))


@needs_compiler
def test_compiled_nlp_gives_the_virtual_machines_closed_loops_bit_for_bit(monkeypatch):
    libraries, library = [], codegen.library
    monkeypatch.setattr(codegen, "library", lambda *args: libraries.append(library(*args)) or libraries[-1])
    compiled = _loops(monkeypatch, True)
    built = len(libraries)  # one per problem structure (postures 3 and 4 share theirs)
    assert built and all(path and path.endswith(".so") for path in libraries)
    interpreted = _loops(monkeypatch, False)
    assert libraries[built:] == [None] * built
    for a, b in zip(compiled, interpreted):
        for name in SERIES:
            np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    assert compiled[0].iterations.sum() > 40  # IPOPT iterated: the comparison is not of empty solves


@needs_compiler
def test_the_library_is_compiled_once_per_source_and_reused(tmp_path, monkeypatch):
    import casadi as ca

    monkeypatch.setenv("BEETLEBENCH_CACHE", str(tmp_path))
    x, p = ca.SX.sym("x", 2), ca.SX.sym("p")
    solver = ca.nlpsol("s", "ipopt", {"x": x, "p": p, "f": ca.sumsqr(x - p)}, {"ipopt": {"print_level": 0},
                                                                            "print_time": False})
    first = codegen.library(solver, "toy")
    assert first is not None and first.startswith(str(tmp_path / "casadi"))
    stamp = (tmp_path / "casadi").stat().st_mtime_ns, sorted(p.name for p in (tmp_path / "casadi").iterdir())
    assert codegen.library(solver, "toy") == first
    assert ((tmp_path / "casadi").stat().st_mtime_ns, sorted(p.name for p in (tmp_path / "casadi").iterdir())) == stamp
    loaded = ca.nlpsol("s", "ipopt", first, {"ipopt": {"print_level": 0}, "print_time": False})
    np.testing.assert_allclose(np.array(loaded(x0=[0, 0], p=3.0)["x"]).ravel(), [3.0, 3.0])


def test_without_a_compiler_or_when_switched_off_the_nlp_stays_interpreted(monkeypatch, caplog):
    import casadi as ca

    x = ca.SX.sym("x")
    solver = ca.nlpsol("s", "ipopt", {"x": x, "f": (x - 1) ** 2}, {"ipopt": {"print_level": 0}, "print_time": False})
    monkeypatch.setenv("BEETLEBENCH_CODEGEN", "0")
    assert codegen.library(solver, "toy") is None
    monkeypatch.setenv("BEETLEBENCH_CODEGEN", "1")
    monkeypatch.setattr(codegen, "compiler", lambda: None)
    assert codegen.library(solver, "toy") is None


@needs_compiler
def test_a_failing_compile_is_logged_and_leaves_the_nlp_interpreted(tmp_path, monkeypatch, caplog):
    import casadi as ca

    monkeypatch.setenv("BEETLEBENCH_CACHE", str(tmp_path))
    monkeypatch.setattr(codegen, "FLAGS", (*codegen.FLAGS, "--no-such-flag"))
    x = ca.SX.sym("x")
    solver = ca.nlpsol("s", "ipopt", {"x": x, "f": (x - 2) ** 2}, {"ipopt": {"print_level": 0}, "print_time": False})
    with caplog.at_level(logging.WARNING, logger=codegen.__name__):
        assert codegen.library(solver, "broken") is None
    assert "compiling broken failed" in caplog.text
    assert not list((tmp_path / "casadi").glob("*.so"))
