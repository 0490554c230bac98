"""Thesis label notation: (1 1 0), [1 - -] phi = 0°, [- -0.3335 1]."""

from __future__ import annotations

import numpy as np
import pytest

from tracer.base.active import ActiveSet

from graphs.labels import constant_inputs, curve_label, format_value, label_entries, point_label

LI = (0, 1, 2)


@pytest.mark.parametrize(
    ("value", "text"),
    [
        (0.0, "0.0"),
        (-0.0, "0.0"),
        (3e-12, "0.0"),
        (-0.33347, "-0.3335"),
        (0.33347, "0.3335"),
        (0.71372, "0.7137"),
        (-0.71372, "-0.7137"),
        (0.5, "0.5"),
        (1.0, "1.0"),
        (2.0, "2.0"),
        (1.41421356, "1.414"),
        (9.99996, "10.0"),
        (12345.6, "12350.0"),
        (2.5e-5, "0.000025"),
    ],
)
def test_format_value(value: float, text: str) -> None:
    assert format_value(value) == text


def test_format_value_digits() -> None:
    assert format_value(-0.71372, digits=3) == "-0.714"
    assert format_value(6.2915026, digits=5) == "6.2915"


def test_point_labels_thesis_examples() -> None:
    assert point_label(ActiveSet.of({0: 1, 1: 1, 2: 1}), LI, 3) == "(1 1 1)"
    assert point_label(ActiveSet.of({0: 1, 1: 1, 2: 0}), LI, 3) == "(1 1 0)"
    assert point_label(ActiveSet.of({0: 1, 1: 0}), LI, 3, suffix=" phi = 0°") == "(1 0 -) phi = 0°"


def test_curve_labels_thesis_examples() -> None:
    assert curve_label(ActiveSet.of({0: 1, 1: 1}), LI, 3) == "[1 1 -]"
    assert curve_label(ActiveSet.of({0: 1, 2: 1}), LI, 3) == "[1 - 1]"
    assert curve_label(ActiveSet.of({0: 1}), LI, 3, suffix=" phi = 0°") == "[1 - -] phi = 0°"
    assert curve_label(ActiveSet(), LI, 3, {1: 0.0, 2: 0.0}) == "[- 0.0 0.0]"
    assert curve_label(ActiveSet.of({2: 1}), LI, 3, {1: -0.33347}) == "[- -0.3335 1]"
    assert curve_label(ActiveSet.of({1: 1}), LI, 3, {2: 0.71372}) == "[- 1 0.7137]"


def test_label_indices_map_inputs_to_g_positions() -> None:
    # g = (w, l1, l2): input i sits at g position i + 1; g[0] (an intermediate) is not labeled.
    active = ActiveSet.of({0: 1, 1: 0, 2: 1})
    assert label_entries(active, (1, 2), 2) == ["0", "1"]
    assert point_label(active, (1, 2), 2) == "(0 1)"


def test_active_entry_wins_over_constant() -> None:
    assert curve_label(ActiveSet.of({0: 0}), LI, 3, {0: 0.25}) == "[0 - -]"


def test_mismatched_input_count_raises() -> None:
    with pytest.raises(ValueError, match="3 entries for 2 inputs"):
        point_label(ActiveSet(), LI, 2)


def test_constant_inputs_detects_fold_constants() -> None:
    n = 7
    t = np.linspace(-1.0, 1.0, n)
    v = np.column_stack([t, np.full(n, -0.33347), np.full(n, np.pi / 3)])
    lo, hi = np.full(3, -np.pi / 3), np.full(3, np.pi / 3)
    # input 2 is active (not free); input 0 varies; input 1 is constant off the bounds
    assert constant_inputs(v, [0, 1], lo, hi) == {1: pytest.approx(-0.33347, abs=1e-15)}


def test_constant_inputs_excludes_bounds_variation_and_short_curves() -> None:
    lo, hi = np.zeros(3), np.ones(3)
    v = np.array([[0.2, 1.0, 0.5], [0.4, 1.0, 0.5 + 2e-7], [0.6, 1.0, 0.5]])
    assert constant_inputs(v, [0, 1, 2], lo, hi) == {}  # 1 at a bound; 2 varies by 2e-7 > tol
    assert constant_inputs(v, [2], lo, hi, tol=1e-6) == {2: pytest.approx(0.5 + 2e-7 / 3)}
    assert constant_inputs(v[:1], [0, 1, 2], lo, hi) == {}
    assert constant_inputs(np.zeros((0, 3)), [0], lo, hi) == {}
    v_nan = v.copy()
    v_nan[1, 2] = np.nan
    assert constant_inputs(v_nan, [2], lo, hi, tol=1e-6) == {}
