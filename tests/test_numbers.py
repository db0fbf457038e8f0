"""Typed numbers (core/numbers.py): the grammar, its bounds, extended precision, and every place a user types one."""

import math
import time

import mpmath
import pytest
from click.testing import CliRunner
from conftest import run_cli

from armrank.core.errors import InputError
from armrank.core.numbers import MAX_LENGTH, Number, looks_like_number, number, parse_number

HOSTILE = ["9**9**9**9", "1e400", "10**10**10", "+".join(["1"] * 5000), "__import__('os')", "inf", "-nan", "1/0", "(1e99*1e99)"]


def _refused_quickly(call, *args, **kwargs) -> InputError:
    t0 = time.perf_counter()
    with pytest.raises(InputError) as e:
        call(*args, **kwargs)
    assert time.perf_counter() - t0 < 0.5, (args, time.perf_counter() - t0)
    assert "Traceback" not in str(e.value)
    return e.value


@pytest.mark.parametrize("text, value", [
    ("pi/2", math.pi / 2), ("-3e-2", -0.03), ("2*pi/3", 2 * math.pi / 3), ("(1+2)/3", 1.0), ("0.5", 0.5),
    (" -pi ", -math.pi), ("0.3**2", 0.09), ("2**-3", 0.125), ("+4 - -1", 5.0), ("1_000", 1000.0), ("7", 7.0),
])
def test_grammar(text, value):
    n = parse_number(text, "x")
    assert n == Number(text.strip(), n.value)
    assert n.value == pytest.approx(value, rel=1e-15, abs=0) and number(text, "x") == n.value
    assert math.copysign(1.0, parse_number("-0", "x").value) == 1.0  # no negative zero in reports


@pytest.mark.parametrize("text, why", [
    ("9**9**9**9", "exponent 9 is out of range"), ("10**10**10", "exponent 10 is out of range"),
    ("1e400", "out of range: 1e400 exceeds 1e100 in magnitude"), ("(1e99*1e99)", "intermediate result exceeds"), ("2**0.5", "exponent 0.5"),
    ("+".join(["1"] * 5000), f"is too long (at most {MAX_LENGTH})"), ("__import__('os')", "Call is not allowed"),
    ("inf", "is not finite"), ("-nan", "is not finite"), ("1/0", "divides by zero"), ("0**-2", "divides by zero"),
    ("abc", "unknown name 'abc'"), ("", "no value given"), ("1j", "not a real number"), ("True", "not a real number"),
    ("().__class__", "is not a number"), ("[1]", "List is not allowed"), ("1 if 1 else 0", "IfExp is not allowed"),
    ("1+", "is not a number"), ("+".join(["1"] * 60), "is too complex (179 syntax nodes, at most 100)"), ("1 < 2", "Compare is not allowed"),
])
def test_refusals_name_the_field_and_the_grammar(text, why):
    e = _refused_quickly(parse_number, text, "links.2.offset")
    assert e.field == "links.2.offset" and why in e.message, e.message
    assert "pi/2" in e.allowed and "**" in e.allowed
    assert str(e).startswith("links.2.offset: ") and "\n" not in str(e)


def test_extended_precision_is_the_expression_not_its_double():
    with mpmath.workdps(60):
        half_pi = parse_number("pi/2", "at").mp(60)
        assert abs(half_pi - mpmath.pi / 2) < mpmath.mpf(10) ** -59
        assert abs(mpmath.mpf(parse_number("pi/2", "at").value) - mpmath.pi / 2) > mpmath.mpf(10) ** -18  # the double is not
        assert abs(parse_number("1/3", "x").mp(60) - mpmath.mpf(1) / 3) < mpmath.mpf(10) ** -59
        assert abs(parse_number("0.1", "x").mp(60) - mpmath.mpf(1) / 10) < mpmath.mpf(10) ** -59
        assert abs(parse_number("-2*pi/3 + 0.3**2", "x").mp(60) - (-2 * mpmath.pi / 3 + mpmath.mpf(9) / 100)) < mpmath.mpf(10) ** -58
    assert float(parse_number("2*pi/3", "x").mp()) == pytest.approx(2 * math.pi / 3, rel=1e-16)


def test_looks_like_number_tells_numbers_from_words():
    assert all(looks_like_number(t) for t in ("0.5", "pi", "pi/2", "-3e-2", "9**9**9**9", "(1+2)/3"))
    assert not any(looks_like_number(t) for t in ("horizontal", "arm2", "true", "[0, 0, 1]", "e", "-", ""))


# --- every call site -------------------------------------------------------------------------------------------
def _planar(offset="0.0", sensed=None):
    d = {"kind": "planar", "links": [{"joint": "R", "mass": 1.0, "length": 0.5, "offset": offset},
                                     {"joint": "R", "mass": 1.0, "length": 0.5}]}
    if sensed is not None:
        d["sensed"] = sensed
    return d


def test_spec_angles_and_set_values_use_the_parser():
    from armrank.core.arms.spec import apply_sets, spec_from_dict

    assert spec_from_dict(_planar("pi/2")).links[0].offset == math.pi / 2
    assert _refused_quickly(spec_from_dict, _planar("9**9**9**9")).field == "links.1.offset"
    s = spec_from_dict(_planar())
    assert apply_sets(s, {"links.1.offset": "-pi/4", "m2": "0.3**2", "plane": "horizontal"}).links[0].offset == -math.pi / 4
    assert apply_sets(s, {"m2": "0.3**2"}).links[1].mass == pytest.approx(0.09, rel=1e-15)
    for bad in HOSTILE:
        e = _refused_quickly(apply_sets, s, {"links.1.offset": bad})
        assert e.field == "set links.1.offset", (bad, str(e))


def test_set_on_a_printed_model_and_the_tui_parameter_inputs_use_the_parser():
    from armrank.core.arms.targets import resolve
    from armrank.tui.session import check_param

    model = resolve("scara", sets={"m1": "2*0.25"})[0]
    assert {str(k): v for k, v in model.params.items()}["m1"] == 0.5
    assert _refused_quickly(resolve, "scara", sets={"m1": "9**9**9**9"}).field == "set m1"
    assert check_param("m1", "pi/4") == math.pi / 4
    for bad in HOSTILE:
        assert _refused_quickly(check_param, "m1", bad).field == "m1"


def test_at_keeps_typed_coordinates_and_refuses_empty_ones():
    from armrank.core.arms.targets import resolve
    from armrank.core.model.io import IO
    from armrank.core.operating.point import parse_at

    model = resolve("two-link")[0]
    io = IO.default(model.n)
    p = parse_at("q=pi/2, -3e-2", model, io)
    assert list(p.q) == [math.pi / 2, -0.03] and [x.text for x in p.exact] == ["pi/2", "-3e-2"]
    with mpmath.workdps(60):
        assert abs(p.exact[0].mp(60) - mpmath.pi / 2) < mpmath.mpf(10) ** -59
    assert parse_at("origin", model, io).exact == (Number("0", 0.0), Number("0", 0.0))
    for bad, why in (("q=0,,0", "coordinate 2 is empty"), ("q=0,", "coordinate 2 is empty"), ("q=", "coordinate 1 is empty"),
                     ("q=1,x", "coordinate 2: 'x' is not a number")):
        e = _refused_quickly(parse_at, bad, model, io)
        assert e.field == "at" and why in e.message, e.message
    for bad in HOSTILE:
        e = _refused_quickly(parse_at, f"q=0,{bad}", model, io)
        assert e.field == "at" and "coordinate 2" in e.message


def test_equilibria_in_closed_form_are_exact():
    """A gravity torque ``a cos phi`` (or ``b sin phi``) vanishes at multiples of pi/2: those equilibria keep their
    exact coordinates (a rank decision at them is made at the point itself, not at its doubles)."""
    from armrank.core.arms.targets import resolve
    from armrank.core.model.io import IO
    from armrank.core.operating.point import parse_at

    model = resolve("two-link")[0]
    p = parse_at("equilibrium:0", model, IO.default(model.n))
    assert p.free_equilibrium and [x.text for x in p.exact] == ["0", "-pi/2"] and all(x.exact for x in p.exact)
    assert list(p.q) == [0.0, -math.pi / 2]
    pend = resolve("pendubot")[0]
    p = parse_at("equilibrium:3", pend, IO([0], ["q1"]))
    assert [x.text for x in p.exact] == ["pi", "0"] and p.label == "equilibrium:3 (up-up)"


def test_over_bounds_use_the_parser():
    from armrank.core.arms.presets import build_preset
    from armrank.core.sweep.grid import parse_over

    m = build_preset("two-link")
    assert list(parse_over("q1=-pi/2:pi/2:3", m).values) == [-math.pi / 2, 0.0, math.pi / 2]
    for bad in HOSTILE:
        assert _refused_quickly(parse_over, f"q1=0:{bad}:3", m).field == "over q1"
        assert _refused_quickly(parse_over, f"q1=0,{bad}", m).field == "over q1"
    assert _refused_quickly(parse_over, "q1=0,,1", m).field == "over q1"


# --- one sensed parser -----------------------------------------------------------------------------------------
def test_sensed_has_one_grammar_for_specs_and_options():
    from armrank.core.arms.spec import spec_from_dict
    from armrank.core.model.io import parse_sensed, sensed_outputs

    assert parse_sensed("q1, dq2,ee", 2) == ["q1", "dq2", "ee"] and parse_sensed(None, 2) == ["q1", "q2"]
    assert sensed_outputs(2, ee=False) == ["q1", "q2", "dq1", "dq2"]
    assert spec_from_dict(_planar(sensed=["dq1", "ee"])).sensed == ["dq1", "ee"]
    for bad in (["q3"], ["q1", "q1"], ["q0"], ["dq01"], ["x"]):
        with pytest.raises(InputError) as from_option:
            parse_sensed(",".join(bad), 2)
        with pytest.raises(InputError) as from_spec:
            spec_from_dict(_planar(sensed=bad))
        assert str(from_spec.value) == str(from_option.value) and from_option.value.field == "sensed", bad
    with pytest.raises(InputError) as e:
        parse_sensed("ee", 2, "no end effector here")
    assert e.value.message == "no end effector here" and "ee" not in e.value.allowed


# --- the front ends' words for a field -------------------------------------------------------------------------
def test_the_command_line_and_the_tui_name_fields_their_own_way():
    from armrank.cli.main import input_message, option_for
    from armrank.tui.fields import describe, label_for

    assert [option_for(f) for f in ("actuated", "set m2", "over q1", "output", "target", "scara.toml: links.1.mass")] == \
        ["--actuated", "--set m2", "--over q1", "-o", "TARGET", "scara.toml: links.1.mass"]
    e = InputError("output", "directory 'x' does not exist")
    assert input_message(e) == "-o: directory 'x' does not exist" and describe(e) == "path: directory 'x' does not exist"
    assert [label_for(f) for f in ("at", "set m2", "over q1", "links.2.mass")] == ["operating point", "m2", "swept q1", "links.2.mass"]


@pytest.mark.parametrize("args, needle", [
    (["analyze", "two-link", "--at", "q=0,,0"], "--at: cannot read 'q=0,,0': coordinate 2 is empty"),
    (["analyze", "two-link", "--at", "q=0,9**9**9**9"], "--at: cannot read 'q=0,9**9**9**9': coordinate 2: "),
    (["analyze", "two-link", "--at", "q=1e400,0"], "--at: cannot read 'q=1e400,0': coordinate 1: '1e400' is out of range"),
    (["analyze", "scara", "--set", "m1=9**9**9**9"], "--set m1: '9**9**9**9': the exponent 9 is out of range"),
    (["analyze", "scara", "--set", "m1=__import__('os')"], "--set m1: \"__import__('os')\" is not a number"),
    (["analyze", "planar-chain", "--n", "2", "--set", "links.1.offset=10**10**10"], "--set links.1.offset: '10**10**10'"),
    (["analyze", "scara", "--set", "m1=" + "+".join(["1"] * 5000)], "--set m1: an expression of 9999 characters is too long"),
    (["sweep", "two-link", "--over", "q1=0:9**9**9**9:3"], "--over q1: '9**9**9**9'"),
    (["analyze", "scara", "--sensed", "q1,q1"], "--sensed: 'q1' listed twice"),
])
def test_the_command_line_refuses_hostile_numbers_in_one_line(args, needle, tmp_path):
    from armrank.cli.main import cli

    t0 = time.perf_counter()
    r = CliRunner().invoke(cli, args + (["-o", str(tmp_path / "s.json")] if args[0] == "sweep" else []))
    assert time.perf_counter() - t0 < 10  # refused before any derivation
    assert r.exit_code == 2, r.output
    lines = r.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("armrank: error: " + needle), r.output
    assert "Traceback" not in r.output


def test_a_real_process_refuses_an_empty_coordinate():
    r = run_cli("analyze", "two-link", "--at", "q=0,,0")
    assert r.returncode == 2 and "Traceback" not in r.stderr + r.stdout
    assert r.stderr.strip().splitlines() == [
        "armrank: error: --at: cannot read 'q=0,,0': coordinate 2 is empty (allowed: q=v1,...,vn with numbers or pi expressions, one per joint)"]
