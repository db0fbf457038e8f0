"""The one formatter (armrank.core.text): one line, significant digits, read back to the values."""

from __future__ import annotations

import ast

import numpy as np
import pytest

from armrank.core.sweep.margins import metric_name
from armrank.core.text import matrix, number, vector


@pytest.mark.parametrize("x", [0.0, -0.0, 1e-300, -2.943, 123456.789, 8.11281, -12.96827, 3.0e12, 1 / 3])
def test_number_reads_back_within_its_digits(x):
    s = number(x, 4)
    assert s != "-0"
    back = float(s)
    assert back == pytest.approx(x, rel=5e-4, abs=0.0)


def test_rounded_zero_and_specials():
    assert number(-1e-30, 2) == "-1e-30"
    assert number(-0.0) == "0"
    assert number(float("inf")) == "inf" and number(float("-inf")) == "-inf" and number(float("nan")) == "nan"


def test_vector_and_matrix_are_one_line_and_read_back():
    rng = np.random.default_rng(3)
    M = rng.normal(size=(3, 4)) * 10.0 ** rng.integers(-5, 5, size=(3, 4))
    s = matrix(M, 6)
    assert "\n" not in s and "array" not in s
    back = np.array(ast.literal_eval(s))
    assert back.shape == M.shape
    assert np.allclose(back, M, rtol=5e-6, atol=0)
    v = vector(np.array([0.0, -0.0, -2.943]))
    assert v == "[0, 0, -2.943]"
    assert matrix(np.array([1.5, 2.0])) == "[1.5, 2]"


def test_metric_names_are_words():
    assert metric_name("ctrb_pbh") == "controllability margin (PBH)"
    assert metric_name("obsv_staircase") == "observability staircase margin"
    assert "J(q)" in metric_name("lel_sigma_min")
    assert "_" not in "".join(metric_name(k) for k in ("ctrb_pbh", "obsv_pbh", "ctrb_sigma_min", "lel_sigma_min"))
    assert metric_name("unknown_key") == "unknown_key"
