"""``armrank diff OLD.json NEW.json``: what changed between two canonical JSON reports.

Tolerance-aware (a number moved when ``|new - old| > atol + rtol * |old|``), and each field at its own
precision (reports/precision.py): a field known to 3 digits moved only when it changed by more than one
unit of its 3rd digit, whatever ``--rtol`` says; a field left out of canonical files (the minimiser
``details.distance.s``) is not compared, so reports written before it was left out still compare.  The changes come
in order of consequence, after the inputs that changed (what was asked: the arm's parameters, the operating point,
the motors, the sensors, the engine; two reports of one arm at different points are compared as one analysis
whose point changed), the verdict flips (rank tests of eqs. 6-7), then changed matrices with the
entries that moved, then applicability changes, then new or gone warnings, then any other field.
Both shapes of a report are read: one analysis, or ``{"schema", "analyses": [...]}``.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field

from armrank.core.errors import InputError
from armrank.core.readcap import read_capped_json_text
from armrank.reports import escape
from armrank.reports.canonical import SCHEMA
from armrank.reports.precision import ignored, resolution

MATRICES = ("A0", "B0", "D0")
VERDICT_KEYS = ("controllability", "observability")
HANDLED = {"techniques", "warnings", "schema"}


@dataclass
class Diff:
    old: str
    new: str
    rtol: float
    atol: float
    inputs: list[dict] = field(default_factory=list)  # what was asked differently: the reasons for what follows
    verdicts: list[dict] = field(default_factory=list)
    matrices: list[dict] = field(default_factory=list)
    applicability: list[dict] = field(default_factory=list)
    warnings: list[dict] = field(default_factory=list)
    other: list[dict] = field(default_factory=list)

    @property
    def changed(self) -> bool:
        return bool(self.inputs or self.verdicts or self.matrices or self.applicability or self.warnings or self.other)


def load_report(path: str, which: str) -> dict:
    """Read one report; every problem is an :class:`InputError` naming ``OLD``/``NEW``."""
    text = read_capped_json_text(path, which, "report")
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as e:
        raise InputError(which, f"{path!r} is not JSON ({e.msg} at line {e.lineno})") from None
    except RecursionError:
        raise InputError(which, f"{path!r} is nested too deeply to be an armrank report") from None
    if not isinstance(doc, dict) or "schema" not in doc:
        raise InputError(which, f"{path!r} is not an armrank report (no \"schema\" key)", SCHEMA)
    check_report(doc, which)
    return doc


def check_report(doc: dict, which: str) -> None:
    """The structure :func:`diff_docs` reads (analyses, their techniques, verdicts, matrices, warnings),
    refused as ``InputError(which <field>)`` when a hand edit broke it."""
    def bad(where: str, what: str) -> InputError:
        return InputError(f"{which} {where}", f"is not {what}", SCHEMA)

    items = doc.get("analyses", [doc])
    if not isinstance(items, list):
        raise bad("analyses", "a list of analyses")
    for i, a in enumerate(items):
        w = f"analyses[{i}]" if "analyses" in doc else "(analysis)"
        if not isinstance(a, dict):
            raise bad(w, "an analysis (an object)")
        for key in ("arm", "operating_point"):
            if not isinstance(a.get(key, {}), dict):
                raise bad(f"{w}.{key}", "an object")
        if not isinstance(a.get("warnings") or [], list):
            raise bad(f"{w}.warnings", "a list of texts")
        techs = a.get("techniques") or {}
        if not isinstance(techs, dict):
            raise bad(f"{w}.techniques", "an object of techniques")
        for tid, t in techs.items():
            wt = f"{w}.techniques.{tid}"
            if not isinstance(t, dict):
                raise bad(wt, "a technique's result (an object)")
            if not isinstance(t.get("warnings") or [], list):
                raise bad(f"{wt}.warnings", "a list of texts")
            for k in VERDICT_KEYS:
                r = t.get(k)
                if r is not None and not (isinstance(r, dict) and isinstance(r.get("warnings") or [], list)):
                    raise bad(f"{wt}.{k}", "a rank test (an object)")
            for m in MATRICES:
                M = t.get(m)
                if M is not None and not (isinstance(M, list) and all(isinstance(row, list) for row in M)
                                          and len({len(row) for row in M}) <= 1):
                    raise bad(f"{wt}.{m}", "a matrix (a list of rows of one length)")


def analyses_of(doc: dict) -> dict[str, dict]:
    """The analyses of a report keyed by ``arm@operating point`` (order kept)."""
    items = doc.get("analyses", [doc])
    out: dict[str, dict] = {}
    for a in items:
        key = f"{a.get('arm', {}).get('name', '?')}@{a.get('operating_point', {}).get('label', '?')}"
        k, i = key, 2
        while k in out:
            k, i = f"{key}#{i}", i + 1
        out[k] = a
    return out


def _moved(a, b, rtol: float, atol: float, field: str = "", anc_a: tuple = (), anc_b: tuple = ()) -> bool:
    """Whether ``a`` -> ``b`` is a change: beyond the user's tolerances and beyond the field's own precision
    (:func:`armrank.reports.precision.resolution` of its path ``field``; ``anc_*`` its enclosing containers)."""
    if isinstance(a, bool) or isinstance(b, bool) or not isinstance(a, (int, float)) or not isinstance(b, (int, float)):
        return a != b
    try:
        if not (math.isfinite(a) and math.isfinite(b)):  # NaN, inf: only the same non-finite value is no change
            return not (a == b or (math.isnan(a) and math.isnan(b)))
        step = abs(b - a)
        return step > atol + rtol * abs(a) and (not field or step > resolution(field, a, b, anc_a, anc_b) * (1 + 1e-9))
    except OverflowError:  # an integer beyond float64 (a hand-edited 10**400): compared exactly
        return a != b


def _matrix_changes(a, b, rtol, atol, field: str = "", anc: tuple = ((), ())) -> dict | None:
    if a is None or b is None:
        return None if a is b else {"shape": [_shape(a), _shape(b)], "entries": []}
    if _shape(a) != _shape(b):
        return {"shape": [_shape(a), _shape(b)], "entries": []}
    f = f"{field}.#.#" if field else ""
    entries = [{"row": i + 1, "col": j + 1, "old": x, "new": y}
               for i, (ra, rb) in enumerate(zip(a, b, strict=True)) for j, (x, y) in enumerate(zip(ra, rb, strict=True))
               if _moved(x, y, rtol, atol, f, anc[0] + (a, ra), anc[1] + (b, rb))]
    return {"shape": None, "entries": entries} if entries else None


def _shape(m):
    return None if m is None else [len(m), len(m[0]) if m else 0]


def _walk(a, b, path: str, rtol, atol, out: list[dict], field: str = "", anc_a: tuple = (), anc_b: tuple = (),
          whole: tuple | None = None) -> None:
    """Compare ``a`` and ``b`` at ``path`` (as printed); ``field`` is the path in the precision table's form
    (keys joined by ".", a list index as "#") and ``anc_*`` the containers enclosing ``a``, ``b``; ``whole``
    the dicts that ``a``, ``b`` are filtered copies of (the precision rules read their siblings there)."""
    if isinstance(a, dict) and isinstance(b, dict):
        pa, pb = whole or (a, b)
        for k in sorted(set(a) | set(b)):
            f = f"{field}.{k}" if field else str(k)
            if ignored(f):
                continue
            if k not in a:
                out.append({"path": f"{path}.{k}", "old": None, "new": b[k], "what": "added"})
            elif k not in b:
                out.append({"path": f"{path}.{k}", "old": a[k], "new": None, "what": "removed"})
            else:
                _walk(a[k], b[k], f"{path}.{k}", rtol, atol, out, f, anc_a + (pa,), anc_b + (pb,))
    elif isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        f = f"{field}.#"
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            _walk(x, y, f"{path}[{i}]", rtol, atol, out, f, anc_a + (a,), anc_b + (b,))
    elif _moved(a, b, rtol, atol, field, anc_a, anc_b):
        out.append({"path": path, "old": a, "new": b, "what": "changed"})


def _warnings_of(a: dict) -> set[str]:
    ws = set(a.get("warnings") or [])
    for tid, t in (a.get("techniques") or {}).items():
        ws |= {f"{tid}: {w}" for w in t.get("warnings") or []}
        for k in VERDICT_KEYS:
            if t.get(k):
                ws |= {f"{tid}, {k}: {w}" for w in t[k].get("warnings") or []}
    return ws


def _point(a: dict) -> str:
    p = a.get("operating_point") or {}
    return f"{p.get('label', '?')} (q = {_num(p.get('q'))})"


def diff_inputs(key: str, a: dict, b: dict, d: Diff) -> None:
    """What was asked differently of one arm: each parameter (``m2: 0.3 -> 0.05``), the operating point, the motors,
    the sensors, the engine, armrank's version (when a report records it)."""
    arm_a, arm_b = a.get("arm") or {}, b.get("arm") or {}
    pa, pb = arm_a.get("parameters") or {}, arm_b.get("parameters") or {}
    for name in sorted(set(pa) | set(pb)):
        if pa.get(name) != pb.get(name):
            d.inputs.append({"analysis": key, "input": "parameter", "name": name, "old": pa.get(name), "new": pb.get(name)})
    qa, qb = (a.get("operating_point") or {}), (b.get("operating_point") or {})
    if (qa.get("label"), qa.get("q")) != (qb.get("label"), qb.get("q")):
        d.inputs.append({"analysis": key, "input": "point", "name": "operating point", "old": _point(a), "new": _point(b)})
    for field_, name in (("actuated", "motors"), ("sensed", "sensors")):
        if a.get(field_) != b.get(field_):
            d.inputs.append({"analysis": key, "input": field_, "name": name, "old": a.get(field_), "new": b.get(field_)})
    ea, eb = (arm_a.get("engine") or {}).get("name"), (arm_b.get("engine") or {}).get("name")
    if ea != eb:
        d.inputs.append({"analysis": key, "input": "engine", "name": "engine", "old": ea, "new": eb})
    va, vb = a.get("armrank_version"), b.get("armrank_version")
    if va != vb:
        d.inputs.append({"analysis": key, "input": "version", "name": "armrank", "old": va, "new": vb})


def diff_analyses(key: str, a: dict, b: dict, d: Diff) -> None:
    diff_inputs(key, a, b, d)
    ta, tb = a.get("techniques") or {}, b.get("techniques") or {}
    for tid in sorted(set(ta) | set(tb)):
        x, y = ta.get(tid), tb.get(tid)
        if x is None or y is None:
            d.applicability.append({"analysis": key, "technique": tid, "old": None if x is None else x.get("applicable"),
                                    "new": None if y is None else y.get("applicable"),
                                    "what": "technique added" if x is None else "technique removed"})
            continue
        if x.get("applicable") != y.get("applicable"):
            d.applicability.append({"analysis": key, "technique": tid, "old": x.get("applicable"), "new": y.get("applicable"),
                                    "what": y.get("reason") or x.get("reason") or ""})
        for k in VERDICT_KEYS:
            rx, ry = x.get(k) or {}, y.get(k) or {}
            if rx.get("full") != ry.get("full") or rx.get("rank") != ry.get("rank"):
                d.verdicts.append({"analysis": key, "technique": tid, "test": k,
                                   "old": {"rank": rx.get("rank"), "required": rx.get("required"), "full": rx.get("full")},
                                   "new": {"rank": ry.get("rank"), "required": ry.get("required"), "full": ry.get("full")}})
        for mname in MATRICES:
            ch = _matrix_changes(x.get(mname), y.get(mname), d.rtol, d.atol, f"techniques.{tid}.{mname}",
                                 ((a, ta, x), (b, tb, y)))
            if ch:
                d.matrices.append({"analysis": key, "technique": tid, "matrix": mname, **ch})
        rest_x = {k: v for k, v in x.items() if k not in MATRICES + ("warnings", "applicable", "verdict")}
        rest_y = {k: v for k, v in y.items() if k not in MATRICES + ("warnings", "applicable", "verdict")}
        for k in VERDICT_KEYS:
            for r in (rest_x, rest_y):
                if r.get(k):
                    r[k] = {kk: vv for kk, vv in r[k].items() if kk not in ("warnings", "rank", "full")}
        _walk(rest_x, rest_y, f"{key}: techniques.{tid}", d.rtol, d.atol, d.other, f"techniques.{tid}", (a, ta), (b, tb), (x, y))
    wa, wb = _warnings_of(a), _warnings_of(b)
    d.warnings += [{"analysis": key, "what": "new", "warning": w} for w in sorted(wb - wa)]
    d.warnings += [{"analysis": key, "what": "gone", "warning": w} for w in sorted(wa - wb)]
    _walk(_rest(a), _rest(b), key + ":", d.rtol, d.atol, d.other, "", (), ())


def _rest(a: dict) -> dict:
    """The fields of an analysis left to "other changes": not the techniques, nor the inputs :func:`diff_inputs` lists."""
    out = {k: v for k, v in a.items() if k not in HANDLED | {"actuated", "sensed", "armrank_version"}}
    if isinstance(out.get("arm"), dict):
        arm = {k: v for k, v in out["arm"].items() if k != "parameters"}
        if isinstance(arm.get("engine"), dict):  # its name is an input; why it was chosen is an other change
            arm["engine"] = {k: v for k, v in arm["engine"].items() if k != "name"}
        out["arm"] = arm
    if isinstance(out.get("operating_point"), dict):
        out["operating_point"] = {k: v for k, v in out["operating_point"].items() if k not in ("label", "q")}
    return out


def diff_docs(old: dict, new: dict, rtol: float = 1e-9, atol: float = 1e-12, names=("OLD", "NEW")) -> Diff:
    if old.get("schema") != new.get("schema"):
        raise InputError("schema", f"{names[0]} is {old.get('schema')!r} and {names[1]} is {new.get('schema')!r}: "
                         "reports of different schema versions cannot be compared; regenerate both with one armrank")
    if old.get("schema") != SCHEMA:
        raise InputError("schema", f"{old.get('schema')!r} is not a schema this armrank reads", SCHEMA)
    d = Diff(names[0], names[1], rtol, atol)
    aa, ab = analyses_of(old), analyses_of(new)
    for key_a, key_b in _moved_points(aa, ab):  # one arm at another point: one analysis whose point changed
        name = key_a.split("@", 1)[0]
        diff_analyses(f"{name}@{key_a.split('@', 1)[1]} -> {key_b.split('@', 1)[1]}", aa.pop(key_a), ab.pop(key_b), d)
    for key in list(aa) + [k for k in ab if k not in aa]:
        if key not in ab or key not in aa:
            d.applicability.append({"analysis": key, "technique": None, "old": key in aa, "new": key in ab,
                                    "what": "analysis removed" if key not in ab else "analysis added"})
            continue
        diff_analyses(key, aa[key], ab[key], d)
    return d


def _moved_points(aa: dict[str, dict], ab: dict[str, dict]) -> list[tuple[str, str]]:
    """The analyses only OLD has and only NEW has, paired by arm in order when an arm has as many of each: the same
    arm analysed at other points (``pendubot@origin`` and ``pendubot@equilibrium:3``)."""
    gone = [k for k in aa if k not in ab]
    new = [k for k in ab if k not in aa]
    pairs = []
    for arm in dict.fromkeys(k.split("@", 1)[0] for k in gone):
        g = [k for k in gone if k.split("@", 1)[0] == arm]
        n = [k for k in new if k.split("@", 1)[0] == arm]
        if len(g) == len(n):
            pairs += list(zip(g, n, strict=True))
    return pairs


def diff_files(old: str, new: str, rtol: float = 1e-9, atol: float = 1e-12) -> Diff:
    a, b = load_report(old, "OLD"), load_report(new, "NEW")
    try:
        return diff_docs(a, b, rtol, atol, names=(old, new))
    except RecursionError:
        raise InputError("NEW", f"{old!r} or {new!r} is nested too deeply to be an armrank report", SCHEMA) from None


def _v(r: dict) -> str:
    if r.get("full") is None:
        return "—"
    return f"rank {r['rank']}/{r['required']} ({'full' if r['full'] else 'deficient'})"


def _num(x) -> str:
    return f"{x:.12g}" if isinstance(x, float) else json.dumps(x)


def format_diff(d: Diff, fmt: str = "text") -> str:
    if fmt == "json":
        return json.dumps({**asdict(d), "changed": d.changed}, indent=2, sort_keys=True) + "\n"
    md = fmt == "markdown"
    t = escape.markdown if md else escape.visible  # every string of the reports compared is data, one line
    lines: list[str] = []
    if not d.changed:
        return (f"**No change** between {t(d.old)} and {t(d.new)} (rtol {d.rtol:g}, atol {d.atol:g}).\n" if md
                else f"no change (rtol {d.rtol:g}, atol {d.atol:g})\n")

    def head(title: str, count: int) -> None:
        lines.append(f"\n### {title} ({count})\n" if md else f"{title} ({count}):")

    if md:
        lines.append(f"## armrank diff: {t(d.old)} → {t(d.new)}\n\nrtol {d.rtol:g}, atol {d.atol:g}")
    if d.inputs:
        head("Inputs changed", len(d.inputs))
        for i in d.inputs:
            lines.append(f"{'- ' if md else '  '}{t(str(i['analysis']))} {t(str(i['name']))}: {t(_num(i['old']))} -> {t(_num(i['new']))}")
    if d.verdicts:
        head("Verdict flips", len(d.verdicts))
        if md:
            lines += ["| analysis | technique | test | old | new |", "|---|---|---|---|---|"]
        for v in d.verdicts:
            lines.append(f"| {t(v['analysis'])} | {t(v['technique'])} | {t(v['test'])} | {t(_v(v['old']))} | **{t(_v(v['new']))}** |" if md
                         else f"  {t(v['analysis'])} {t(v['technique'])} {t(v['test'])}: {t(_v(v['old']))} -> {t(_v(v['new']))}")
    if d.matrices:
        head("Changed matrices", len(d.matrices))
        for m in d.matrices:
            title = t(f"{m['analysis']} {m['technique']} {m['matrix']}")
            if m["shape"]:
                shape = f"{title}: shape {t(m['shape'][0])} -> {t(m['shape'][1])}"
                lines.append(f"- {shape}" if md else f"  {shape}")
                continue
            lines.append(f"- {title}: {len(m['entries'])} entries moved" if md else f"  {title}: {len(m['entries'])} entries moved")
            for e in m["entries"][:20]:
                lines.append(f"  - ({e['row']},{e['col']}): {t(_num(e['old']))} → {t(_num(e['new']))}" if md
                             else f"    ({e['row']},{e['col']}): {t(_num(e['old']))} -> {t(_num(e['new']))}")
            if len(m["entries"]) > 20:
                lines.append(f"    ... and {len(m['entries']) - 20} more")
    if d.applicability:
        head("Applicability changes", len(d.applicability))
        for a in d.applicability:
            who = t(f"{a['analysis']} {a['technique']}" if a["technique"] else a["analysis"])
            lines.append(f"{'- ' if md else '  '}{who}: {t(_num(a['old']))} -> {t(_num(a['new']))} {t(a['what'])}".rstrip())
    if d.warnings:
        head("Warnings", len(d.warnings))
        for w in d.warnings:
            lines.append(f"{'- ' if md else '  '}{t(w['what'])}: {t(w['analysis'])} {t(w['warning'])}")
    if d.other:
        head("Other changes", len(d.other))
        for o in d.other[:50]:
            lines.append(f"{'- ' if md else '  '}{t(o['path'])}: {t(_num(o['old']))} -> {t(_num(o['new']))}")
        if len(d.other) > 50:
            lines.append(f"  ... and {len(d.other) - 50} more")
    return "\n".join(lines) + "\n"
