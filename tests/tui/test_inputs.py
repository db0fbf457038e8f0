"""The TUI's input checks without a screen: parameter values and spec files for the editor."""

import os
import shutil

import pytest
from conftest import REPO

from armrank.core.arms.spec import check_field
from armrank.core.errors import InputError
from armrank.tui.editor_arm import check_planar, default_spec, load_editable
from armrank.tui.screens.editor import typed
from armrank.tui.session import check_param


def test_parameter_ranges_follow_the_spec():
    assert check_param("b1", "0") == 0.0 and check_param("I2", "0") == 0.0 and check_param("J1", "0") == 0.0
    assert check_param("lc1", "0", {"l1": 0.5}) == 0.0 and check_param("g", "-9.81") == -9.81
    with pytest.raises(InputError) as e:
        check_param("lc2", "0.6", {"l2": 0.5})
    assert str(e.value) == "lc2: centre of mass at 0.6 m is beyond the link (length 0.5 m) (allowed: 0 <= lc2 <= 0.5)"
    for name, text, msg in (("m1", "0", "m1: 0 must be positive (allowed: > 0)"), ("b1", "-1", "b1: -1 is negative (allowed: >= 0)"),
                            ("l1", "nan", "l1: 'nan' is not finite"), ("m2", "heavy", "m2: 'heavy' is not a number")):
        with pytest.raises(InputError) as e:
            check_param(name, text)
        assert str(e.value).startswith(msg), str(e.value)


def test_editor_loads_only_what_it_can_edit(tmp_path):
    shutil.copy(os.path.join(REPO, "core", "examples", "planar_rrp.toml"), tmp_path / "ok.toml")
    shutil.copy(os.path.join(REPO, "core", "examples", "scara_dh.toml"), tmp_path / "dh.toml")
    (tmp_path / "blob.toml").write_bytes(b"\xff\xfe\x00binary")
    (tmp_path / "adir").mkdir()
    spec = load_editable(str(tmp_path / "ok.toml"))
    assert [lk.joint for lk in spec.links] == ["R", "R", "P"]
    for name, msg in (("dh.toml", "dh.toml: kind: 'dh' arms cannot be edited here"), ("blob.toml", "blob.toml: cannot read the file"),
                      ("adir", "is a directory"), ("missing.toml", "path: ")):
        with pytest.raises(InputError) as e:
            load_editable(str(tmp_path / name))
        assert msg in str(e.value), str(e.value)
    d = default_spec(1)
    d["kind"] = "dh"
    with pytest.raises(InputError) as e:
        check_planar(d)
    assert e.value.field == "kind" and e.value.allowed == "planar"


def test_editor_fields_are_checked_by_the_spec_validator_on_its_paths():
    d = default_spec(2)
    d["links"][1]["length"] = 0.4
    check_field(d, "links.2.com", typed("0.4"))  # at the tip: allowed
    with pytest.raises(InputError) as e:
        check_field(d, "links.2.com", typed(" 0.5 "))
    assert str(e.value) == ("links.2.com: centre of mass at 0.5 m is beyond the link (length 0.4 m) "
                            "(allowed: 0 <= com <= 0.4 m, the distance from the joint along the link)")
    with pytest.raises(InputError) as e:
        check_field(d, "links.1.mass", typed("heavy"))
    assert e.value.field == "links.1.mass" and "'heavy' is not a number" in str(e.value)
    with pytest.raises(InputError) as e:
        check_field(d, "gravity", typed("-1"))
    assert str(e.value).startswith("gravity: -1 is negative")
    d["links"][0]["mass"] = -1.0  # another field's error is not this field's
    assert check_field(d, "gravity", 3.7) is None
    with pytest.raises(InputError) as e:
        check_field(d, "links[0].mass", 1.0)  # the one syntax: links.K.field, K 1-based
    assert "links.K.<field>" in str(e.value)


def test_equilibria_say_they_count_from_0_as_the_command_line_does():
    """The operating-point dialog's list: `equilibrium K (--at equilibrium:K)`, K from 0 (the CLI's contract),
    next to joints counted from 1; picking K analyses the point --at equilibrium:K gives."""
    import numpy as np

    from armrank.core.arms.targets import resolve
    from armrank.core.model.io import IO
    from armrank.core.operating.point import parse_at
    from armrank.tui.session import equilibria

    model, act, _ = resolve("pendubot")
    eqs = equilibria(model, act, ["q1", "q2"])
    assert len(eqs.points) == 4
    assert "counts from 0, as --at equilibrium:K does; joints count from 1" in eqs.message
    for k, (label, at) in enumerate(eqs.points):
        assert at == f"equilibrium:{k}" and label.startswith(f"equilibrium {k} (--at equilibrium:{k})  ")
        p = parse_at(at, model, IO(act, ["q1", "q2"]))
        from armrank.core.numbers import parse_number

        q = [parse_number(x, "q").value for x in label.split("q=[")[1].rstrip("]").split(",")]  # pi, 0: found in closed form
        assert np.allclose(q, p.q, atol=5e-3)


def test_the_editors_typed_arm_reads_and_writes_the_spec_schema(tmp_path):
    """A file's arm through the editor's typed EditorArm and back is the same spec, keys the editor has no
    field for (description, a link's label and offset) included; an edit is a new arm, the old one unchanged."""
    from armrank.core.arms.spec import load_spec, spec_to_dict, spec_to_toml
    from armrank.tui.editor_arm import EditorArm

    path = tmp_path / "arm.toml"
    d = spec_to_dict(load_spec(os.path.join(REPO, "core", "examples", "planar_rrp.toml")))
    d["description"] = "kept as written"
    d["links"][1].update(label="elbow", offset=0.25)
    path.write_text(spec_to_toml(check_planar(d)))
    arm = load_editable(str(path))
    assert isinstance(arm, EditorArm) and EditorArm.from_dict(arm.to_dict()) == arm
    assert check_planar(arm) == load_spec(str(path))
    assert spec_to_toml(check_planar(arm)) == path.read_text()
    heavier = arm.set("links.2.mass", 9.0)
    assert heavier.links[1].mass == 9.0 and arm.links[1].mass != 9.0 and heavier != arm
    assert heavier.get("links.2.mass") == 9.0 and heavier.links[1].extra == arm.links[1].extra
    fewer = arm.with_links(arm.links[:1])
    assert fewer.sensed == tuple(o for o in arm.sensed if o in ("q1", "dq1", "ee"))
