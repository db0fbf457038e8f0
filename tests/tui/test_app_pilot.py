"""Pilot tests of the app as a whole: quit, help, command palette, cancel, NO_COLOR, n links."""

import pytest

pytest.importorskip("textual")

from tuihelp import make_app, sync, wait_analysis


@sync
async def test_ctrl_q_quits_with_status_0_from_a_modal():
    app = make_app()
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("question_mark")
        await pilot.pause()
        from armrank.tui.screens.modals import HelpScreen

        assert isinstance(app.screen, HelpScreen)
        assert "ctrl+q" in str(app.screen.query_one("#help-text").render())
        await pilot.press("ctrl+q")
    assert app.return_code == 0


@sync
async def test_command_palette_opens_a_preset():
    from armrank.tui.screens.results import ResultsScreen

    app = make_app()
    async with app.run_test(size=(100, 30)) as pilot:
        await pilot.press("ctrl+p")
        await pilot.pause(0.3)
        await pilot.press(*"Analyse two-link")
        await pilot.pause(0.5)
        await pilot.press("enter")
        scr = await wait_analysis(pilot)
        assert isinstance(scr, ResultsScreen) and scr.analysis.model.name == "two-link"


def test_cancel_discards_the_running_analysis(monkeypatch):
    import time

    from armrank.core.analysis import pipeline

    build = pipeline.build

    def slow_build(req):  # a derivation long enough to cancel, whatever the machine's speed
        time.sleep(1.0)
        return build(req)

    monkeypatch.setattr(pipeline, "build", slow_build)
    _cancel()


@sync
async def _cancel():
    from armrank.tui.screens.presets import PresetScreen

    app = make_app()
    async with app.run_test(size=(100, 30)) as pilot:
        from armrank.tui.screens.results import ResultsScreen

        # a chain that takes seconds to derive (the SCARA's analysis now ends within one key press)
        app.open_preset("planar-chain", 7)
        for _ in range(500):
            if isinstance(app.screen, ResultsScreen) and app.screen.running:
                break
            await pilot.pause(0.01)
        else:
            raise AssertionError("the analysis never started")
        assert app.screen.analysis is None
        await pilot.press("escape")
        await pilot.pause()
        await app.workers.wait_for_complete()
        await pilot.pause()
        assert isinstance(app.screen, PresetScreen)  # nothing to show: back to the list
        assert any("analysis cancelled" in n.message and "discarded" in n.message for n in app._notifications)


@sync
async def test_stays_responsive_while_analysing():
    from armrank.tui.screens.results import ResultsScreen

    app = make_app()
    async with app.run_test(size=(100, 30)) as pilot:
        await pilot.press("enter")
        scr = app.screen
        assert isinstance(scr, ResultsScreen)
        await pilot.press("3")  # switch tab while the worker runs
        assert scr.query_one("#tabs").active == "ranks"
        await wait_analysis(pilot)
        assert "controllability: rank 6/6" in str(scr.query_one("#ranks-text").render())


@sync
async def test_hao_number_of_links():
    app = make_app()
    async with app.run_test(size=(100, 30)) as pilot:
        await pilot.press("down", "down", "enter")
        scr = await wait_analysis(pilot)
        assert scr.analysis.model.n == 3
        await pilot.press("n")
        await pilot.pause()
        app.screen.query_one("#path-input").value = "99"
        await pilot.press("enter")
        await pilot.pause()
        assert any("99 links is out of range (allowed: 1..30)" in n.message for n in app._notifications), [n.message for n in app._notifications]
        await pilot.press("n")
        await pilot.pause()
        app.screen.query_one("#path-input").value = "2"
        await pilot.press("enter")
        scr = await wait_analysis(pilot)
        assert scr.analysis.model.n == 2
        assert scr.query_one("#col-reference").verdict == ("controllable", "observable")
        assert len(scr.param_names) == len(scr.analysis.model.params)


def test_no_color_is_honoured(monkeypatch):
    monkeypatch.setenv("NO_COLOR", "1")
    app = make_app()
    assert app.no_color
    from armrank.tui.widgets.verdicts import badge

    # without colour the badge still reads: a mark and a word
    assert badge(True, "controllable", "uncontrollable").plain.strip() == "✔ controllable"
    assert badge(False, "controllable", "uncontrollable").plain.strip() == "✘ uncontrollable"


@sync
async def test_a_spec_file_the_validator_refuses_opens_in_the_editor(tmp_path):
    """Issue 27: ``armrank tui bad.toml`` (a negative mass) showed the message, then an empty results screen
    whose keys all answered "no analysis yet"; the file could not be fixed in the editor."""
    from armrank.tui.screens.editor import EditorScreen

    bad = tmp_path / "bad.toml"
    bad.write_text('name = "bad"\nkind = "planar"\n[[links]]\njoint = "R"\nmass = -1.0\nlength = 0.5\n')
    app = make_app(target=str(bad))
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        scr = app.screen
        assert isinstance(scr, EditorScreen) and scr.arm.name == "bad" and scr.arm.links[0].mass == -1.0
        assert "links.1.mass: -1 is negative" in str(scr.query_one("#editor-status").render())
        mass = scr.query_one("#in-link-mass")
        mass.focus()
        await pilot.press("ctrl+a", "ctrl+k", "2")
        await pilot.pause()
        assert scr.arm.links[0].mass == 2.0
    # a file that is not TOML at all: the message, and the arm list stays
    (tmp_path / "worse.toml").write_text("links = [")
    app = make_app(target=str(tmp_path / "worse.toml"))
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        from armrank.tui.screens.presets import PresetScreen

        assert isinstance(app.screen, PresetScreen)
        assert any("fix the file and open it again" in n.message for n in app._notifications)
