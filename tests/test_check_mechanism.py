"""tracer.check_mechanism: every family and built-in passes; a wrong sign, a bad home or bad names are
caught and named (function, block, entry)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import tracer
from tracer.mechanisms import PlanarStewart, Serial3R, Stewart63, get_mechanism
from tracer.mechanisms.planar_parallel import PlanarParallel

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


@pytest.mark.parametrize("mech", ["planar-stewart", "serial-3r", "stewart-6-3", "planar_stewart.toml",
                                  "stewart_6_3.toml", "serial_3r.toml", "rpr_triangle.toml", "hexapod_6_6.toml",
                                  "serial_4r.toml"])
def test_every_mechanism_passes(mech):
    m = get_mechanism(str(EXAMPLES / mech) if mech.endswith(".toml") else mech)
    report = tracer.check_mechanism(m, strict=True)
    assert report.ok and report.points == 5
    assert report.worst < 1e-6
    assert str(report).startswith(f"{m.name}: ok")


class _WrongSign(PlanarParallel):
    """dl3/dy with the wrong sign."""

    def inputs_with_jacobian(self, u, w):
        v, du, dw = super().inputs_with_jacobian(u, w)
        du = du.copy()
        du[2, 1] = -du[2, 1]
        return v, du, dw


def test_a_wrong_sign_is_caught_and_named():
    m = _WrongSign([[0, 0], [10, 0], [5, 12]], [[-1, 0], [1, 0], [0, 1.5]], [6, 6, 4], [10, 10, 8])
    report = tracer.check_mechanism(m)
    assert not report.ok
    # inputs_jacobian calls inputs_with_jacobian in this family, so both are wrong, at the same entry only
    assert sorted(p.split(" = ")[0] for p in report.problems) == [
        "inputs_jacobian: dv/du[2, 1] (d l3 / d y)", "inputs_with_jacobian: dv/du[2, 1] (d l3 / d y)"]
    assert "analytic" in report.problems[0] and "by finite differences at u = " in report.problems[0]
    with pytest.raises(tracer.MechanismCheckError, match=r"dv/du\[2, 1\]"):
        tracer.check_mechanism(m, strict=True)


class _BadSerial(Serial3R):
    input_angle_names = ("t1", "t2", "q")

    def outputs_jacobian(self, v, w):
        du, dw = super().outputs_jacobian(v, w)
        return du[:, :2], dw  # a column short

    def home(self):
        return np.array([2.0, 0.0, 0.0]), np.zeros(0)  # t1 = 2 rad > pi/3


def test_shapes_home_and_names_are_checked():
    problems = tracer.check_mechanism(_BadSerial()).problems
    text = "\n".join(problems)
    assert "outputs_jacobian: du/dv has shape (2, 2); expected (2, 3)" in text
    assert "home: input t1 = 2 is outside its limits" in text
    assert "input_angle_names ['q'] are not among ['t1', 't2', 't3']" in text


class _Passive(Stewart63):
    def constraints(self, u, w):
        c, du, dw = super().constraints(u, w)
        return c, du, dw * 0.0  # the platform heights' orientation terms forgotten


def test_constraint_jacobians_are_checked():
    problems = tracer.check_mechanism(_Passive(mechanical=True)).problems
    assert problems and all(p.startswith("constraints: dc/dw[") for p in problems)
    assert any("(d zT2 / d beta)" in p for p in problems)


def test_home_of_the_builtins_is_consistent():
    for m in (PlanarStewart(), Stewart63(mechanical=True)):
        assert tracer.check_mechanism(m, samples=0).ok
