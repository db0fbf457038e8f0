"""Focus: Tab order follows what is on the screen, every focus stop shows it has focus, and the
Parameters tab reads link by link with its first Tab on the first value."""

import pytest

pytest.importorskip("textual")

from tuihelp import make_app, sync, wait_analysis


def test_parameters_read_link_by_link():
    from armrank.core.model.params import by_link, link_of

    chain = ["I1", "I2", "b1", "b2", "g", "l1", "l2", "lc1", "lc2", "m1", "m2"]  # sorted by name, as the model holds them
    assert by_link(chain) == ["m1", "l1", "lc1", "I1", "b1", "m2", "l2", "lc2", "I2", "b2", "g"]
    assert by_link(["J1", "J2", "J3", "g", "l1", "l2", "m1", "m2", "m3"]) == ["m1", "l1", "J1", "m2", "l2", "J2", "m3", "J3", "g"]
    dh = ["Izz1", "Izz2", "a1", "a2", "b1", "b2", "cx1", "cx2", "g", "m1", "m2", "Ixy1", "d1"]
    assert by_link(dh) == ["m1", "a1", "d1", "cx1", "Ixy1", "Izz1", "b1", "m2", "a2", "cx2", "Izz2", "b2", "g"]
    assert by_link(["m10", "m2", "zeta", "g", "k1"]) == ["k1", "m2", "m10", "g", "zeta"]  # unknown kinds after the known ones
    assert [link_of(n) for n in ("lc12", "g", "Izz3")] == [12, None, 3]


def _stops(screen):
    return [w for w in screen.focus_chain]


def _in_screen_order(stops) -> bool:
    """Each stop starts below, or on the same row to the right of, the one before it."""
    at = [(w.region.y, w.region.x) for w in stops]
    return at == sorted(at)


async def _check(pilot, name: str, seen: dict[str, list[str]]) -> None:
    """The focus chain of the screen runs top to bottom, left to right; focusing a pane that only
    scrolls changes what is drawn (it is tinted: no invisible stop; inputs, lists, tables and buttons
    have Textual's own focus styles)."""
    app = pilot.app
    scr = app.screen
    stops = _stops(scr)
    assert stops, name
    assert _in_screen_order(stops), (name, [(w.id, w.region) for w in stops])
    seen[name] = [w.id or type(w).__name__ for w in stops]
    for w in stops:
        if type(w).__module__ != "textual.containers" or not scr.region.overlaps(w.region):  # a plain scrolling pane
            continue  # below the fold: focusing it scrolls it into view first
        scr.set_focus(None)
        await pilot.pause()
        before = app.export_screenshot()
        scr.set_focus(w, scroll_visible=False)
        await pilot.pause()
        assert app.export_screenshot() != before, (name, w)


@pytest.mark.slow  # 4-10 s: make test stays well under 10 minutes on CI; make test-slow (CI) runs it
@sync
async def test_tab_order_follows_the_screen_and_m2_is_six_tabs_into_the_parameters():
    from armrank.tui.widgets.number_input import ParamInput

    seen: dict[str, list[str]] = {}
    app = make_app()
    async with app.run_test(size=(80, 24)) as pilot:
        await _check(pilot, "presets", seen)
        await pilot.press("n")
        await pilot.pause()
        await _check(pilot, "editor", seen)
        app.screen.set_focus(None)
        await pilot.press("escape")
        await pilot.pause()
        await pilot.press(*["down"] * 6, "enter")  # the pendubot: five parameters per link, two links
        scr = await wait_analysis(pilot)
        assert scr.analysis.model.name == "pendubot"
        for k in "12345":
            await pilot.press(k)
            await pilot.pause()
            await _check(pilot, f"results {k}", seen)
        assert scr.param_names[:6] == ["m1", "l1", "lc1", "I1", "b1", "m2"] and scr.param_names[-1] == "g"
        await pilot.press("6", "tab")
        await pilot.pause()
        first = app.focused
        assert isinstance(first, ParamInput) and scr.param_names[int(first.id.removeprefix("param-"))] == "m1"
        assert first.region.height == 1 and first.region.y < 24  # on the screen, not a hidden stop
        tabs = 1
        while scr.param_names[int(app.focused.id.removeprefix("param-"))] != "m2":
            await pilot.press("tab")
            tabs += 1
        assert tabs == 6  # m1 l1 lc1 I1 b1 m2: the issue counted 15 for the alphabetical list
        await pilot.press("up", "up")
        assert scr.param_names[int(app.focused.id.removeprefix("param-"))] == "I1"
        await pilot.press("down")
        assert scr.param_names[int(app.focused.id.removeprefix("param-"))] == "b1"
        assert _in_screen_order(_stops(scr))
        # the value typed in a focused input is still a parameter, with its own row and message
        app.focused.value = "-1"
        await pilot.pause()
        err = scr.query_one(f"#param-err-{scr.param_names.index('b1')}")
        assert err.display and ">= 0" in str(err.render())
        app.focused.value = "0.1"
        await pilot.pause()
        assert ">= 0" not in str(err.render())  # a valid value: at most "not applied yet" (issue 27), never the error
        await _check(pilot, "results 6", seen)
    # the panes of widgets are not stops themselves; a pane that only scrolls is one
    assert seen["results 1"][1:] == ["summary-scroll"]
    assert seen["results 2"][1:] == ["col-linearization", "col-linear", "col-modified_linear", "col-reference"]
    assert seen["results 4"][1:] == []  # no printed values to audit: the hidden table is no stop
    assert seen["editor"][0] == "in-name"


@pytest.mark.slow
@sync
async def test_tab_order_of_the_dialogs_and_the_sweep_view():
    seen: dict[str, list[str]] = {}
    app = make_app(show_timings=False)
    async with app.run_test(size=(120, 40)) as pilot:
        await pilot.press("enter")
        scr = await wait_analysis(pilot)
        scr.set_focus(None)
        for key, name in (("o", "operating point"), ("i", "inputs and outputs"), ("e", "export"), ("question_mark", "help")):
            await pilot.press(key)
            await pilot.pause()
            await _check(pilot, name, seen)
            app.screen.set_focus(None)
            await pilot.press("escape")
            await pilot.pause()
        await pilot.press("s")
        await pilot.pause()
        await _check(pilot, "sweep", seen)
    assert seen["sweep"][-4:] == ["sweep-run", "sweep-over2", "sweep-export", "sweep-body"]  # the run row, left to right
    assert seen["help"] == ["help-box", "help-close"]
