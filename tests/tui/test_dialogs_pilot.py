"""Issue 27's leftovers, each reproduced as a user met it: check boxes that read the same on and off, the
operating-point dialog, the path dialogs, a refused spec file's derived values, a burst of keys across a
Tab, and the editor's labels at 80 columns."""

import pytest
from tuihelp import burst, make_app, sync, wait_analysis

pytest.importorskip("textual")


async def _editor(pilot):
    from armrank.tui.screens.editor import EditorScreen

    await pilot.press("n")
    await pilot.pause()
    assert isinstance(pilot.app.screen, EditorScreen)
    return pilot.app.screen


def _lines(widget) -> list[str]:
    """The text of a widget's rendered lines, as a terminal shows it."""
    return [widget.render_line(y).text for y in range(widget.size.height)]


# ---- 1. check boxes -------------------------------------------------------------------------------------


@sync
async def test_check_boxes_read_x_when_on_and_blank_when_off():
    """Issue 27: every box read ``▐X▌``, on or off (only the X's brightness differed, also under NO_COLOR)."""
    app = make_app()
    async with app.run_test(size=(80, 24)) as pilot:
        scr = await _editor(pilot)
        sensed = scr.query_one("#sensed-list")
        rows = [line.strip() for line in _lines(sensed) if "q1" in line or "dq1" in line or "ee" in line]
        assert rows == ["[x] q1", "[ ] dq1", "[ ] ee"]  # a new arm senses its joint positions
        sensed.focus()
        sensed.highlighted = 1
        await pilot.press("space")  # dq1 on
        await pilot.pause()
        assert scr.arm.sensed == ("q1", "dq1")
        rows = [line.strip() for line in _lines(sensed) if "q1" in line or "ee" in line]
        assert rows == ["[x] q1", "[x] dq1", "[ ] ee"]
        assert not any(ch in "".join(_lines(sensed)) for ch in "▐▌")


@sync
async def test_io_dialog_boxes_follow_the_choice():
    app = make_app(first="pendubot")
    async with app.run_test(size=(80, 24)) as pilot:
        await wait_analysis(pilot)
        await pilot.press("i")
        await pilot.pause()
        act = app.screen.query_one("#io-actuated")
        marks = [line.strip()[:3] for line in _lines(act) if line.strip().startswith("[")]
        assert marks == ["[x]", "[ ]"]  # pendubot: joint 1 driven, joint 2 free
        # found in tmux: the prompt read "theta1 , relative" (Textual took "[rad]" for markup)
        prompts = [str(act.get_option_at_index(i).prompt) for i in range(act.option_count)]
        assert prompts[1] == "2 R theta2 [rad], relative", prompts
        assert any("[rad]" in line for line in _lines(act))


def test_check_list_prompts_are_plain_text():
    """A prompt is shown as written, never read as markup (a name is data: ``[b]x`` stays ``[b]x``)."""
    from armrank.tui.widgets.checklist import CheckList

    cl = CheckList[str](("[b]x[/b] [rad]", "a", True))
    cl.add_options([("[red]y", "b", False)])
    assert [str(cl.get_option_at_index(i).prompt) for i in range(2)] == ["[b]x[/b] [rad]", "[red]y"]


# ---- 2. the operating-point dialog ---------------------------------------------------------------------


async def _open_point(pilot):
    from armrank.tui.screens.modals import OperatingPointScreen

    await pilot.press("o")
    await pilot.pause()
    dialog = pilot.app.screen
    assert isinstance(dialog, OperatingPointScreen)
    await pilot.app.workers.wait_for_complete()  # the equilibria are listed
    await pilot.pause()
    return dialog


@sync
async def test_point_dialog_starts_from_the_current_point_and_has_buttons():
    """Issue 27: the dialog always started on ``origin`` with ``q=0,0`` whatever the current point, and had
    no buttons or hint."""
    from textual.widgets import Button, OptionList

    app = make_app(first="pendubot")
    async with app.run_test(size=(80, 24)) as pilot:
        await wait_analysis(pilot)
        d = await _open_point(pilot)
        ol = d.query_one("#op-list", OptionList)
        assert app.focused is ol and ol.highlighted == 0 and d.query_one("#op-input").value == "q=0,0"
        assert str(d.query_one("#op-apply", Button).label) == "Apply origin"
        for wid in ("#op-apply", "#op-cancel", "#op-error"):
            assert d.query_one(wid).region.bottom <= 24  # in sight at 80x24 (the list and text above scroll)
        await pilot.press("down", "down", "down", "down")  # equilibrium 3: up-up
        assert str(d.query_one("#op-apply", Button).label) == "Apply equilibrium:3"
        await pilot.click("#op-apply")
        scr = await wait_analysis(pilot)
        assert str(scr.request.at) == "equilibrium:3" and list(scr.analysis.point.q) == pytest.approx([3.141592653589793, 0.0])
        d = await _open_point(pilot)  # back on equilibrium 3, its coordinates in the field
        assert d.query_one("#op-list", OptionList).highlighted == 4 and d.query_one("#op-input").value == "q=pi,0"
        await pilot.press("escape")
        await pilot.pause()
        # a typed point: the dialog opens in the field, with the point as typed
        d = await _open_point(pilot)
        d.query_one("#op-input").focus()
        await pilot.pause()
        d.query_one("#op-input").value = "q=pi/2,0"
        await pilot.press("enter")
        scr = await wait_analysis(pilot)
        assert str(scr.request.at) == "q=pi/2,0"
        d = await _open_point(pilot)
        assert app.focused is d.query_one("#op-input") and d.query_one("#op-input").value == "q=pi/2,0"
        assert str(d.query_one("#op-apply", Button).label) == "Apply q=pi/2,0"
        await pilot.press("escape")  # Cancel: nothing changes
        await pilot.pause()
        assert app.screen is scr and str(scr.request.at) == "q=pi/2,0"


@sync
async def test_point_dialog_enter_on_an_empty_field_and_a_wrong_count_say_why():
    """Issue 27: enter on an empty field did nothing in sight (the message was below the dialog's edge at
    80x24), and three values for two joints said ``(allowed: q=v1,...,v2)``."""
    from armrank.tui.screens.modals import OperatingPointScreen, q_grammar

    assert [q_grammar(n) for n in (1, 2, 3, 4, 7)] == ["q=v1", "q=v1,v2", "q=v1,v2,v3", "q=v1,...,v4", "q=v1,...,v7"]
    app = make_app(first="pendubot")
    async with app.run_test(size=(80, 24)) as pilot:
        await wait_analysis(pilot)
        d = await _open_point(pilot)
        inp = d.query_one("#op-input")
        inp.focus()
        await pilot.pause()
        await pilot.press("ctrl+a", "ctrl+k", "enter")  # emptied, then enter: a message, not the origin
        await pilot.pause()
        err = d.query_one("#op-error")
        assert isinstance(app.screen, OperatingPointScreen) and err.display
        assert str(err.render()).startswith("operating point: nothing typed (allowed: q=v1,v2 with numbers or pi expressions")
        assert err.region.bottom <= 24 and err.region.height >= 1
        await pilot.press(*"1,2,3", "enter")
        await pilot.pause()
        text = str(err.render())
        assert text == "operating point: 3 values typed, the arm has 2 joints (allowed: q=v1,v2 with numbers or pi expressions)"
        await pilot.press("backspace", "backspace", "enter")  # 1,2: applied
        scr = await wait_analysis(pilot)
        assert str(scr.request.at) == "q=1,2" and list(scr.analysis.point.q) == [1.0, 2.0]


# ---- 3. the path dialogs -------------------------------------------------------------------------------


@sync
async def test_save_and_load_dialogs_start_from_the_last_file(tmp_path, monkeypatch):
    """Issue 27: the save and load dialogs forgot the last path (each offered ``my-arm.toml`` again)."""
    import tomllib

    monkeypatch.chdir(tmp_path)
    path = tmp_path / "sub" / "arm.toml"
    app = make_app()
    async with app.run_test(size=(80, 24)) as pilot:
        scr = await _editor(pilot)
        await pilot.press("ctrl+s")
        await pilot.pause()
        inp = app.screen.query_one("#path-input")
        assert inp.value == "my-arm.toml"
        inp.value = str(path)  # no such directory: the dialog stays open with the reason
        await pilot.press("enter")
        await pilot.pause()
        err = app.screen.query_one("#path-error")
        assert err.display and str(err.render()) == f"not saved: path: directory {str(path.parent)!r} does not exist"
        path.parent.mkdir()
        await pilot.press("enter")
        await pilot.pause()
        assert app.screen is scr and tomllib.loads(path.read_text())["links"][0]["mass"] == 1.0
        await pilot.press("a", "ctrl+s")  # a second save starts from the file saved
        await pilot.pause()
        assert app.screen.query_one("#path-input").value == str(path)
        await pilot.press("enter")
        await pilot.pause()
        assert len(tomllib.loads(path.read_text())["links"]) == 2
        await pilot.press("ctrl+o")
        await pilot.pause()
        assert app.screen.query_one("#path-input").value == str(path)


@sync
async def test_open_keeps_the_dialog_on_a_missing_file_and_remembers_the_last(tmp_path):
    """Issue 27: Open closed on a missing file (the message came after the dialog was gone)."""
    from armrank.tui.screens.modals import PathPrompt
    from armrank.tui.screens.presets import PresetScreen

    good = tmp_path / "two.toml"
    good.write_text('name = "two"\nkind = "planar"\n[[links]]\njoint = "R"\nmass = 1.0\nlength = 0.5\n'
                    '[[links]]\njoint = "R"\nmass = 1.0\nlength = 0.5\n')
    app = make_app(export_dir=str(tmp_path))
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        assert isinstance(app.screen, PresetScreen)
        await pilot.press("o")
        await pilot.pause()
        inp = app.screen.query_one("#path-input")
        assert inp.value == str(tmp_path) + "/"
        inp.value = str(tmp_path / "tow.toml")  # a typo
        await pilot.press("enter")
        await pilot.pause()
        assert isinstance(app.screen, PathPrompt)
        err = app.screen.query_one("#path-error")
        assert err.display and str(err.render()) == (f"arm file {str(tmp_path / 'tow.toml')!r} not found "
                                                     "(allowed: a .urdf, .xml (MJCF) or .toml file)")
        assert app.screen.query_one("#path-input").value == str(tmp_path / "tow.toml")  # kept, to correct
        app.screen.query_one("#path-input").value = str(good)
        await pilot.press("enter")
        scr = await wait_analysis(pilot)
        assert scr.analysis.model.n == 2
        await pilot.press("escape")
        await pilot.pause()
        await pilot.press("o")
        await pilot.pause()
        assert app.screen.query_one("#path-input").value == str(good)


# ---- 4. a refused spec file's derived values ----------------------------------------------------------


@sync
async def test_a_refused_file_shows_and_then_derives_its_defaults_from_what_it_says(tmp_path):
    """Issue 27: ``armrank tui bad.toml`` opens the editor; the bad link's inertia shown is the file's (a rod
    of the mass it says, m l^2/12), and fixing the mass gives the fixed rod's inertia (it stayed at the bad
    mass's, negative); a link that states its inertia keeps it."""
    from armrank.core.arms.spec import load_spec
    from armrank.tui.screens.editor import EditorScreen

    text = ('name = "bad"\nkind = "planar"\n[[links]]\njoint = "R"\nmass = 2.0\nlength = 0.6\ninertia = 0.05\n'
            '[[links]]\njoint = "R"\nmass = -3.0\nlength = 0.4\n')
    bad = tmp_path / "bad.toml"
    bad.write_text(text)
    app = make_app(target=str(bad))
    async with app.run_test(size=(120, 40)) as pilot:
        await pilot.pause()
        scr = app.screen
        assert isinstance(scr, EditorScreen)
        assert scr.typed == [{"inertia"}, set()]  # what the file states
        l2 = scr.arm.links[1]
        assert (l2.mass, l2.com, l2.inertia) == (-3.0, 0.2, -3.0 * 0.4**2 / 12)
        await pilot.press("down")  # link 2 in the form
        await pilot.pause()
        mass = scr.query_one("#in-link-mass")
        assert mass.value == "-3" and mass.has_class("-bad") and scr.query_one("#in-link-inertia").value == "-0.04"
        assert mass.content_size.height == 1  # a field marked bad still shows its value
        mass.focus()
        await pilot.press("ctrl+a", "ctrl+k", "3")
        await pilot.pause()
        l1, l2 = scr.arm.links
        assert (l2.mass, l2.inertia) == (3.0, 3.0 * 0.4**2 / 12) and scr.query_one("#in-link-inertia").value == "0.04"
        assert l1.inertia == 0.05  # stated in the file: kept
        # the oracle: the spec loader on the file as fixed
        bad.write_text(text.replace("-3.0", "3.0"))
        ref = load_spec(str(bad))
        assert [lk.inertia for lk in ref.links] == pytest.approx([l1.inertia, l2.inertia], rel=1e-15)
        assert [lk.com for lk in ref.links] == pytest.approx([l1.com, l2.com], rel=1e-15)


# ---- 5. a burst across a Tab ---------------------------------------------------------------------------

KEYS = ["tab", "tab", "backspace", "4", "5", "tab", "ctrl+a", "ctrl+k", "0", "full_stop", "8", "tab", "backspace", "3"]


async def _form_after(keys, fast: bool, reads: tuple[int, ...] = ()):
    app = make_app()
    async with app.run_test(size=(80, 24)) as pilot:
        scr = await _editor(pilot)
        if fast:
            await burst(pilot, *keys, reads=reads)
        else:
            for k in keys:
                await pilot.press(k)
        await pilot.pause()
        fields = {f: scr.query_one(f"#in-link-{f}").value for f in ("mass", "length", "com", "inertia")}
        return fields, scr.arm.links[0], app.focused.id


@sync
async def test_a_burst_across_tabs_lands_where_slow_typing_does():
    """Issue 27: after a Tab in a burst (``Tab 4 5`` in one read), the keys went to the field being left (the
    app resolves Tab only once the key has bubbled up to it), and a centre of mass that follows the length
    was written over what was typed in it."""
    slow = await _form_after(KEYS, fast=False)
    fast = await _form_after(KEYS, fast=True)
    assert fast == slow
    fields, link, focused = fast
    assert (link.mass, link.length) == (45.0, 0.8) and link.inertia == pytest.approx(45 * 0.8**2 / 12)
    assert fields["mass"] == "45" and fields["length"] == "0.8" and focused == "in-link-com"
    assert fields["com"] in ("3", "0.3")  # Textual >= 4 selects a field's text on focus (backspace clears it), 3.x does not


@sync
async def test_a_burst_read_in_two_parts_lands_where_slow_typing_does():
    """CI caught it under load: a burst the terminal reads in two parts (``Tab Tab BSpace`` | ``4 5 Tab ...``)
    ended with mass 0 and length 4 in tmux, since keys a widget handed back after a Tab queued behind the
    second read's.  Three split points (after the backspace, after the second Tab, after the ctrl+k: each
    failed on the widget-level rerouting, 17 of 70 splits and gaps did), against the same keys typed slowly."""
    slow = await _form_after(KEYS, fast=False)
    for split in (3, 6, 9):
        assert await _form_after(KEYS, fast=True, reads=(split,)) == slow, f"split after {split} keys"


@sync
async def test_n_and_the_typing_in_one_burst_type_into_the_editor():
    """Issue 27 left it: ``n`` and the keys after it in one burst lost the typing (``n`` posts "open the editor",
    which the app acts on after the key, and the editor focuses its first field only once it has started), so
    the Tabs and digits went to the preset list.  Now the next key waits for the editor (tui/key_order.py)."""
    app = make_app()
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        await burst(pilot, "n", *KEYS[:11])
        scr = app.screen
        assert type(scr).__name__ == "EditorScreen"
        link = scr.arm.links[0]
        assert (scr.query_one("#in-link-mass").value, scr.query_one("#in-link-length").value) == ("45", "0.8")
        assert (link.mass, link.length) == (45.0, 0.8) and link.inertia == pytest.approx(45 * 0.8**2 / 12)


# ---- 6. the labels at 80 columns -----------------------------------------------------------------------


@pytest.mark.parametrize("width", [80, 120, 200])
@sync
async def test_labels_keep_their_limits_and_fit(width):
    """Issue 27: at 80 columns the labels' limits were cut (``inertia kg m²``, ``friction N m s``, ``gravity m/s²``)."""
    app = make_app()
    async with app.run_test(size=(width, 40)) as pilot:
        scr = await _editor(pilot)
        want = {"link-mass": ">0 kg", "link-length": ">0 m", "link-com": "0..0.5 m", "link-inertia": "≥0 kg m²",
                "link-friction": "≥0 N m s", "gravity": "≥0 m/s²"}
        for fid, limits in want.items():
            lab = scr.query_one(f"#lab-{fid}")
            text = str(lab.render())
            assert limits in text, (fid, text)
            assert all(len(line) <= lab.content_size.width for line in text.splitlines()), (fid, text, lab.content_size)
            assert lab.content_size.height == len(text.splitlines())
        two = scr.query_one("#link-form").has_class("-two-line")
        assert two == (width < 100)  # one line each where 17 + 1 columns per field fit
        # the inputs of a row stay level
        assert len({scr.query_one(f"#in-link-{f}").region.y for f in ("mass", "length", "com", "inertia", "friction")}) == 1
        assert len({scr.query_one(w).region.y for w in ("#in-name", "#sel-kind", "#in-gravity")}) == 1
