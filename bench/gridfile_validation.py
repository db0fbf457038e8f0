"""Reading a sweep file back: armrank's typed checks (core/sweep/gridfile.py) against a schema library.

Issue "One contract" asked whether a schema library should validate grid files instead of code.  This measures,
on one grid file, ``json.loads`` + :func:`check_sweep_dict` against a JSON Schema of the same structure
(jsonschema, Draft 2020-12) and against msgspec's typed decoding (structure and types only; the rules that
relate fields, such as a point's index being its place in the grid or a rank at most 2n, stay code either way).

    PYTHONSAFEPATH=1 .venv/bin/python bench/gridfile_validation.py GRID.json
"""


import json
import sys
import time
from typing import Annotated, Literal


def main(path: str) -> None:
    from pathlib import Path

    text = Path(path).read_text(encoding="utf-8")
    t0 = time.perf_counter()
    d = json.loads(text)
    from armrank.core.sweep.gridfile import check_sweep_dict

    check_sweep_dict(d)
    hand = time.perf_counter() - t0
    print(f"{path}: {len(d['points'])} points, {len(text) / 1e6:.1f} MB")
    print(f"armrank (json.loads + typed checks, no import): {hand:.3f} s")
    try:
        t0 = time.perf_counter()
        import jsonschema

        imp = time.perf_counter() - t0
        num, nonneg = {"type": "number"}, {"type": "number", "minimum": 0}
        margins = {f"{p}_{k}": v for p in ("ctrb", "obsv") for k, v in (
            ("full", {"type": "boolean"}), ("rank", {"type": "integer", "minimum": 0}), ("method", {"type": "string"}),
            ("sigma_min", nonneg), ("pbh", nonneg), ("staircase", nonneg), ("tau", nonneg), ("tau_lower", nonneg))}
        tech = {"type": "object", "required": ["applicable"], "additionalProperties": False,
                "properties": {"applicable": {"type": "boolean"}, "reason": {"type": ["string", "null"]}, **margins}}
        point = {"type": "object", "properties": {
            "index": {"type": "array", "items": {"type": "integer"}}, "q": {"type": "array", "items": num},
            "u": {"type": "array", "items": num}, "equilibrium": {"type": "boolean"}, "solved_passive": {"type": "boolean"},
            "lel_sigma_min": nonneg, "techniques": {"anyOf": [{"type": "null"}, {"type": "object", "additionalProperties": tech}]}}}
        schema = {"type": "object", "required": ["schema", "arm", "axes", "points"], "properties": {
            "schema": {"enum": ["armrank.sweep/1", "armrank.sweep/2"]},
            "arm": {"type": "object", "properties": {"name": {"type": "string"}, "n": {"type": "integer", "minimum": 1, "maximum": 30}}},
            "axes": {"type": "array", "minItems": 1, "items": {"type": "object", "properties": {
                "name": {"type": "string"}, "kind": {"enum": ["q", "param"]}, "values": {"type": "array", "items": num}}}},
            "points": {"type": "array", "items": {"anyOf": [{"type": "null"}, point]}}}}
        t0 = time.perf_counter()
        d = json.loads(text)
        errors = list(jsonschema.Draft202012Validator(schema).iter_errors(d))
        print(f"jsonschema (json.loads + validate; import {imp:.3f} s): {time.perf_counter() - t0:.3f} s, {len(errors)} errors")
    except ImportError:
        print("jsonschema: not installed")
    try:
        t0 = time.perf_counter()
        import msgspec
        from msgspec import Meta, Struct

        imp = time.perf_counter() - t0
        NonNeg = Annotated[float, Meta(ge=0)]
        Rank = Annotated[int, Meta(ge=0)]
        fields = {f"{p}_{k}": (t | None, None) for p in ("ctrb", "obsv") for k, t in (
            ("full", bool), ("rank", Rank), ("method", str), ("sigma_min", NonNeg), ("pbh", NonNeg), ("staircase", NonNeg),
            ("tau", NonNeg), ("tau_lower", NonNeg))}
        Tech = msgspec.defstruct("Tech", [("applicable", bool), ("reason", str | None, None),
                                          *((k, t, v) for k, (t, v) in fields.items())], forbid_unknown_fields=True)
        Point = msgspec.defstruct("Point", [("index", list[Rank]), ("q", list[float]), ("u", list[float]), ("equilibrium", bool),
                                            ("solved_passive", bool, False), ("lel_sigma_min", NonNeg | None, None),
                                            ("techniques", dict[str, Tech] | None, None)], forbid_unknown_fields=True)  # type: ignore[valid-type]

        class Axis(Struct):
            name: str
            kind: Literal["q", "param"]
            values: list[float]

        class Arm(Struct):
            name: str
            n: Annotated[int, Meta(ge=1, le=30)]

        Grid = msgspec.defstruct("Grid", [("schema", Literal["armrank.sweep/1", "armrank.sweep/2"]), ("arm", Arm), ("axes", list[Axis]),
                                          ("points", list[Point | None])])  # type: ignore[valid-type]
        t0 = time.perf_counter()
        msgspec.json.decode(text, type=Grid)
        print(f"msgspec (typed decode; import {imp:.3f} s): {time.perf_counter() - t0:.3f} s")
    except ImportError:
        print("msgspec: not installed")


if __name__ == "__main__":
    main(sys.argv[1])
