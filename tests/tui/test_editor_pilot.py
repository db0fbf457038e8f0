"""Pilot tests of the arm editor: build a three-link R-R-P arm from scratch, bad values refused
inline with the allowed range, TOML save and load, Parameters-tab edits carried back."""

import pytest

pytest.importorskip("textual")

from tuihelp import burst, make_app, sync, wait_analysis


async def _editor(pilot):
    from armrank.tui.screens.editor import EditorScreen

    await pilot.press("n")
    await pilot.pause()
    assert isinstance(pilot.app.screen, EditorScreen)
    return pilot.app.screen


async def _type(pilot, widget_id, text):
    scr = pilot.app.screen
    inp = scr.query_one(widget_id)
    inp.focus()
    await pilot.pause()
    await pilot.press("ctrl+a", "ctrl+k", *text)
    await pilot.pause()
    return inp


@pytest.mark.slow  # 4-10 s: make test stays well under 10 minutes on CI; make test-slow (CI) runs it
@sync
async def test_build_rrp_and_bad_values_inline():
    app = make_app()
    async with app.run_test(size=(80, 24)) as pilot:
        scr = await _editor(pilot)
        await pilot.press("a", "a", "t")
        assert [link.joint for link in scr.arm.links] == ["R", "R", "P"]
        assert scr.arm.sensed == ("q1", "q2", "q3")
        # a mass of zero is refused, with the allowed range, and the spec keeps the last good value
        inp = await _type(pilot, "#in-link-mass", "0")
        assert inp.has_class("-bad")
        err = str(scr.query_one("#err-link").render())
        assert err == "links.3.mass: 0 is not positive (allowed: > 0 kg)"  # the CLI's validator, 1-based links
        assert scr.arm.links[2].mass == 1.0
        # a centre of mass outside the link names the link's length
        await _type(pilot, "#in-link-mass", "2.5")
        assert scr.arm.links[2].mass == 2.5 and not inp.has_class("-bad")
        await _type(pilot, "#in-link-com", "0.7")
        assert ("links.3.com: centre of mass at 0.7 m is beyond the link (length 0.5 m) (allowed: 0 <= com <= 0.5 m"
                in str(scr.query_one("#err-link").render()))
        # analysing is refused while a field is red
        await pilot.press("f5")
        await pilot.pause()
        assert app.screen is scr
        assert "fix the field(s) marked in red first: link 3 com" in str(scr.query_one("#editor-status").render())
        await _type(pilot, "#in-link-com", "0.2")
        assert scr.errors == {} and scr.arm.links[2].com == 0.2
        # shrinking the length below the centre of mass flags the centre of mass
        await _type(pilot, "#in-link-length", "0.1")
        assert scr.errors["link-com"].startswith("links.3.com: centre of mass at 0.2 m is beyond the link (length 0.1 m)")
        await _type(pilot, "#in-link-length", "0.4")
        assert scr.errors == {}
        # a negative gravity and an empty name are refused too
        await _type(pilot, "#in-gravity", "-1")
        assert scr.errors["gravity"] == "gravity: -1 is negative (allowed: >= 0 m/s^2)"
        await _type(pilot, "#in-gravity", "9.81")
        # reorder and motors
        scr.query_one("#links-table").focus()
        await pilot.press("m", "left_square_bracket")
        assert [(l.joint, l.actuated) for l in scr.arm.links] == [("R", True), ("P", False), ("R", True)]
        assert scr.cursor == 1
        await pilot.press("right_square_bracket", "x")
        assert [l.joint for l in scr.arm.links] == ["R", "R"]
        assert scr.arm.sensed == ("q1", "q2")


@sync
async def test_save_and_load_toml(tmp_path):
    import tomllib

    app = make_app()
    path = tmp_path / "rrp.toml"
    async with app.run_test(size=(100, 30)) as pilot:
        await _editor(pilot)
        await pilot.press("a", "a", "t", "m")
        await pilot.press("ctrl+s")
        await pilot.pause()
        app.screen.query_one("#path-input").value = str(path)
        await pilot.press("enter")
        await pilot.pause()
        d = tomllib.loads(path.read_text())
        assert [l["joint"] for l in d["links"]] == ["R", "R", "P"]
        assert [l["actuated"] for l in d["links"]] == [True, True, False]
        # load into a fresh editor
        await pilot.press("escape")
        scr2 = await _editor(pilot)
        assert len(scr2.arm.links) == 1
        scr2.query_one("#links-table").focus()
        await pilot.press("ctrl+o")
        await pilot.pause()
        app.screen.query_one("#path-input").value = str(path)
        await pilot.press("enter")
        await pilot.pause()
        assert [l.joint for l in scr2.arm.links] == ["R", "R", "P"]
        # a file that is not TOML is a message in the dialog, which stays open to correct the path (no traceback)
        bad = tmp_path / "bad.toml"
        bad.write_text("links = [")
        await pilot.press("ctrl+o")
        await pilot.pause()
        assert app.screen.query_one("#path-input").value == str(path)  # the dialog remembers the file loaded
        app.screen.query_one("#path-input").value = str(bad)
        await pilot.press("enter")
        await pilot.pause()
        from armrank.tui.screens.modals import PathPrompt

        assert isinstance(app.screen, PathPrompt)
        err = app.screen.query_one("#path-error")
        assert err.display and "not loaded: bad.toml: TOML syntax error: Invalid value (at end of document)" in str(err.render())
        await pilot.press("escape")
        await pilot.pause()
        assert app.screen is scr2 and [l.joint for l in scr2.arm.links] == ["R", "R", "P"]


@sync
async def test_inertia_and_com_follow_mass_and_length_until_typed():
    """The defaults a spec file gives (com = l/2, inertia = m l^2/12) hold in the editor, follow mass
    and length edits, and stop following once the user types a value."""
    from armrank.core.arms.spec import spec_from_dict
    from armrank.tui.screens.editor import check_planar

    app = make_app()
    async with app.run_test(size=(120, 40)) as pilot:
        scr = await _editor(pilot)
        link = scr.arm.links[0]
        # the oracle: the spec loader's own defaults for a link without com and inertia
        bare = scr.arm.to_dict()
        bare["links"] = [{k: v for k, v in bare["links"][0].items() if k not in ("com", "inertia")}]
        ref = spec_from_dict(bare).links[0]
        assert link.inertia == pytest.approx(ref.inertia, rel=1e-15) and link.com == pytest.approx(ref.com, rel=1e-15)
        await _type(pilot, "#in-link-mass", "3")
        await _type(pilot, "#in-link-length", "0.8")
        link = scr.arm.links[0]  # every edit is a new arm
        assert link.inertia == pytest.approx(3 * 0.8**2 / 12) and link.com == pytest.approx(0.4)
        assert scr.query_one("#in-link-inertia").value == "0.16"
        await _type(pilot, "#in-link-inertia", "0.5")
        await _type(pilot, "#in-link-mass", "2")
        link = scr.arm.links[0]
        assert link.inertia == 0.5  # typed: it stays
        assert link.com == pytest.approx(0.4)
        await _type(pilot, "#in-link-length", "1")
        link = scr.arm.links[0]
        assert link.com == pytest.approx(0.5) and link.inertia == 0.5
        assert check_planar(scr.arm).links[0].inertia == 0.5


@sync
async def test_escape_with_unsaved_changes_asks_first():
    from armrank.tui.screens.editor import EditorScreen
    from armrank.tui.screens.modals import ConfirmScreen

    app = make_app()
    async with app.run_test(size=(80, 24)) as pilot:
        await _editor(pilot)
        await pilot.press("escape")  # nothing changed: straight back
        await pilot.pause()
        assert not isinstance(app.screen, EditorScreen)
        await _editor(pilot)
        await pilot.press("a")
        await pilot.pause()
        await pilot.press("escape")
        await pilot.pause()
        assert isinstance(app.screen, ConfirmScreen)
        await pilot.press("escape")  # no: stay, the arm kept
        await pilot.pause()
        assert isinstance(app.screen, EditorScreen) and len(app.screen.arm.links) == 2
        await pilot.press("escape")
        await pilot.pause()
        await pilot.press("y")  # yes: leave
        await pilot.pause()
        assert not isinstance(app.screen, (EditorScreen, ConfirmScreen))


@pytest.mark.slow  # 4-10 s: make test stays well under 10 minutes on CI; make test-slow (CI) runs it
@sync
async def test_parameters_tab_edits_go_back_to_the_editor():
    """Editor -> f5 -> Parameters tab: m2 and g typed there are in the editor's arm when it is shown
    again, the derived fields of link 2 keep the values analysed, and analysing again from the editor
    gives the arm the results screen analysed."""
    from armrank.tui.screens.editor import EditorScreen
    from armrank.tui.screens.modals import ConfirmScreen
    from armrank.tui.screens.results import ResultsScreen

    app = make_app()
    async with app.run_test(size=(100, 30)) as pilot:
        ed = await _editor(pilot)
        await pilot.press("a")  # two default links
        await pilot.pause()
        inertia2 = ed.arm.links[1].inertia
        await pilot.press("f5")
        res = await wait_analysis(pilot)
        assert "goes back to the editor's arm" in str(res.query_one("#params-intro").render())
        await pilot.press("6")
        await pilot.pause()
        for name, text in (("m2", "2.5"), ("g", "3.7")):
            inp = res.query_one(f"#param-{res.param_names.index(name)}")
            inp.focus()
            inp.value = text
            await pilot.press("enter")
            res = await wait_analysis(pilot)
        analysed = {s.name: v for s, v in res.analysis.model.params.items()}
        assert analysed["m2"] == 2.5 and analysed["g"] == 3.7
        await pilot.press("escape")  # in a Parameters field: leaves the field (issue 27), then the screen
        await pilot.pause()
        await pilot.press("escape")
        await pilot.pause()
        assert app.screen is ed
        link2 = ed.arm.links[1]
        assert link2.mass == 2.5 and ed.arm.gravity == 3.7
        assert link2.inertia == inertia2  # the model analysed kept I2: so does the editor (it stops following m2)
        assert ed.query_one("#in-gravity").value == "3.7"
        assert str(ed.query_one("#links-table").get_cell_at((1, 2))) == "2.5"
        ed.query_one("#links-table").move_cursor(row=1)
        await pilot.pause()
        assert ed.query_one("#in-link-mass").value == "2.5" and ed.query_one("#in-link-inertia").value == f"{inertia2:g}"
        await pilot.press("f5")  # the same arm, analysed from the editor
        again = await wait_analysis(pilot)
        assert isinstance(again, ResultsScreen) and again is not res
        assert {s.name: v for s, v in again.analysis.model.params.items()} == analysed
        await pilot.press("escape")
        await pilot.pause()
        await pilot.press("escape")  # the edits are unsaved: the editor asks
        await pilot.pause()
        assert isinstance(app.screen, ConfirmScreen)
        await pilot.press("n")
        await pilot.pause()
        assert isinstance(app.screen, EditorScreen)


@sync
async def test_parameters_tab_edits_of_a_preset_stay_on_its_screen():
    app = make_app()
    async with app.run_test(size=(100, 30)) as pilot:
        await pilot.press("enter")  # scara
        res = await wait_analysis(pilot)
        assert "not in the preset or file" in str(res.query_one("#params-intro").render())
        await pilot.press("6")
        await pilot.pause()
        inp = res.query_one(f"#param-{res.param_names.index('m3')}")
        inp.focus()
        inp.value = "0.6"
        await pilot.press("enter")
        res = await wait_analysis(pilot)
        assert {s.name: v for s, v in res.analysis.model.params.items()}["m3"] == 0.6
        await pilot.press("escape", "escape", "y", "enter")  # out of the field, back to the list (the edit is lost: asked, yes), scara again
        res = await wait_analysis(pilot)
        assert {s.name: v for s, v in res.analysis.model.params.items()}["m3"] == 0.3


@sync
async def test_quit_with_unsaved_changes_asks_first(tmp_path):
    """ctrl+q asks when the editor holds unsaved changes, even from a screen above it; Stay keeps the
    app and the arm, Quit (or ctrl+q again) ends it with status 0; a saved arm quits at once."""
    from armrank.tui.screens.editor import EditorScreen
    from armrank.tui.screens.modals import ConfirmScreen, HelpScreen

    app = make_app(export_dir=str(tmp_path))
    async with app.run_test(size=(80, 24)) as pilot:
        ed = await _editor(pilot)
        await pilot.press("a", "question_mark")  # a change, then a screen above the editor
        await pilot.pause()
        assert isinstance(app.screen, HelpScreen)
        await pilot.press("ctrl+q")
        await pilot.pause()
        assert isinstance(app.screen, ConfirmScreen) and app.is_running
        assert "not saved" in str(app.screen.query_one(".hint").render())
        await pilot.press("escape")  # Stay
        await pilot.pause()
        assert app.is_running and isinstance(app.screen, HelpScreen) and len(ed.arm.links) == 2
        await pilot.press("escape", "ctrl+s")  # save: nothing left unsaved
        await pilot.pause()
        app.screen.query_one("#path-input").value = str(tmp_path / "arm.toml")
        await pilot.press("enter")
        await pilot.pause()
        assert isinstance(app.screen, EditorScreen) and not ed.unsaved and (tmp_path / "arm.toml").exists()
        await pilot.press("t")  # changed again
        await pilot.press("ctrl+q")
        await pilot.pause()
        assert isinstance(app.screen, ConfirmScreen)
        await pilot.press("ctrl+q")  # insisting quits
        await pilot.pause()
    assert app.return_code == 0


@sync
async def test_quit_is_at_once_without_changes_and_y_quits_from_the_dialog():
    from armrank.tui.screens.modals import ConfirmScreen

    app = make_app()
    async with app.run_test(size=(80, 24)) as pilot:
        await _editor(pilot)
        await pilot.press("ctrl+q")  # nothing changed: quits at once
        await pilot.pause()
    assert app.return_code == 0 and not app.is_running
    app = make_app()
    async with app.run_test(size=(80, 24)) as pilot:
        await _editor(pilot)
        await pilot.press("m", "ctrl+q")
        await pilot.pause()
        assert isinstance(app.screen, ConfirmScreen)
        await pilot.press("y")  # Quit
        await pilot.pause()
    assert app.return_code == 0 and not app.is_running


@sync
async def test_a_burst_of_keys_gives_the_arm_exactly_what_the_field_shows(tmp_path):
    """Issue 27: ``BSpace 4 5`` in one burst on link 1's mass left the field at 4 (the backspace ran last and
    deleted the 5) with the inertia of a 45 kg rod, and the inertia stopped following the mass."""
    import tomllib

    app = make_app()
    path = tmp_path / "burst.toml"
    async with app.run_test(size=(80, 24)) as pilot:
        scr = await _editor(pilot)
        await pilot.press("tab", "tab")  # links table -> sensed list -> link 1's mass
        mass = scr.query_one("#in-link-mass")
        assert app.focused is mass and mass.value == "1"
        await burst(pilot, "backspace", "4", "5")
        assert mass.value == "45"
        link = scr.arm.links[0]
        assert (link.mass, link.inertia, link.com) == (45.0, 45 * 0.5**2 / 12, 0.25)
        assert scr.query_one("#in-link-inertia").value == "0.9375"
        await burst(pilot, "backspace", "backspace", "4")  # BSpace 5 on a field holding 4 kept the 4 and lost the 5
        await burst(pilot, "backspace", "5")
        assert mass.value == "5" and scr.arm.links[0].mass == 5.0
        assert scr.arm.links[0].inertia == 5 * 0.5**2 / 12  # still follows the mass: nobody typed an inertia
        assert scr.typed[0] == set()
        await pilot.press("ctrl+s")
        await pilot.pause()
        app.screen.query_one("#path-input").value = str(path)
        await pilot.press("enter")
        await pilot.pause()
        saved = tomllib.loads(path.read_text())["links"][0]
        assert (saved["mass"], saved["inertia"]) == (5.0, 5 * 0.5**2 / 12)
