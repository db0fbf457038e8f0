"""What the README promises at 80x24: labels, help rows and the sweep selector fit; ``?`` opens help
from every screen, even with a field focused."""

import re

import pytest

pytest.importorskip("textual")

from tuihelp import make_app, sync, wait_analysis


def _text(label) -> str:
    """What a label shows (``render()``: public in every Textual release the tui extra allows)."""
    return str(label.render())


def _fits(label) -> bool:
    """A label's text fits in the columns it was given (nothing cut)."""
    text = _text(label)
    return max(len(line) for line in text.splitlines() or [""]) <= label.content_region.width


def test_help_rows_fit_80_columns_and_name_every_format():
    from armrank.tui.screens.modals import HELP
    from armrank.tui.session import report_formats

    plain = re.sub(r"\[/?b\]", "", HELP)
    assert max(len(line) for line in plain.splitlines()) <= 76  # the help box at 80 columns: 76 of text
    for suffix in report_formats():
        assert suffix in plain, suffix
    for key in ("1 .. 6", "ctrl+s / ctrl+o", "r              analyse again"):
        assert key in plain


@sync
async def test_editor_labels_fit_at_80x24():
    from textual.widgets import Label

    app = make_app()
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("n")
        await pilot.pause()
        scr = app.screen
        labels = [w for w in scr.query(Label) if (w.id or "").startswith("lab-")]
        assert len(labels) >= 7
        for w in labels:
            assert _fits(w), (w.id, _text(w), w.content_region.width)
        assert "inertia" in _text(scr.query_one("#lab-link-inertia", Label))


@sync
async def test_sweep_selector_shows_its_whole_choice_at_80x24():
    from textual.widgets import Select

    app = make_app()
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("enter")
        await wait_analysis(pilot)
        await pilot.press("s")
        await pilot.pause()
        sel = app.screen.query_one("#sweep-metric", Select)
        shown_text = dict((v, k) for k, v in sel._options)[sel.value]
        assert shown_text == "controllability margin (PBH)"
        assert sel.content_region.width >= len(shown_text) + 3  # the text and the arrow
        assert sel.region.height == 1
        run = app.screen.query_one("#sweep-run")
        assert run.region.height == 1 and run.region.right <= 80


@sync
async def test_question_mark_opens_help_from_every_screen():
    from textual.widgets import Input

    from armrank.tui.screens.modals import HelpScreen

    app = make_app()
    async with app.run_test(size=(80, 24)) as pilot:
        async def help_opens():
            await pilot.press("question_mark")
            await pilot.pause()
            assert isinstance(app.screen, HelpScreen), app.screen
            await pilot.press("escape")
            await pilot.pause()

        await help_opens()  # the arm list
        await pilot.press("enter")
        await wait_analysis(pilot)
        await help_opens()  # results
        await pilot.press("s")
        await pilot.pause()
        assert isinstance(app.focused, Input) and app.focused.id == "sweep-from"
        before = app.focused.value
        await help_opens()  # sweep, with the "from" field focused
        assert app.screen.query_one("#sweep-from", Input).value == before  # nothing typed into it
        await pilot.press("escape")
        await pilot.pause()
        await pilot.press("escape")
        await pilot.pause()
        await pilot.press("n")
        await pilot.pause()
        await help_opens()  # editor


@pytest.mark.slow  # moved to make test-slow (CI runs it) to keep make test well under 10 minutes
@sync
async def test_sweep_hint_and_which_motors_progress_fit_80_columns():
    """Issue 27: at 80 columns the sweep view's hint ended in "escape", its progress line in "keeps what is",
    and the Which-motors progress line lost "(escape stops)"."""
    from textual.widgets import Label

    app = make_app(first="pendubot")
    async with app.run_test(size=(80, 24)) as pilot:
        await wait_analysis(pilot)
        await pilot.press("s")
        await pilot.pause()
        hint = app.screen.query_one("#sweep-run-hint", Label)
        assert _text(hint) == "enter or f5 runs; escape stops" and _fits(hint) and hint.region.right <= 80
        app.screen.query_one("#sweep-count").value = "2001"  # long enough to be caught running
        await pilot.press("ctrl+r")
        await pilot.pause()
        status = app.screen.query_one("#sweep-status", Label)
        assert _text(status) == "sweeping…  (escape stops and keeps what is done)"
        assert _fits(status) and status.region.right <= 80 and status.region.height == 1
        await pilot.press("escape")  # stops the sweep
        await app.workers.wait_for_complete()
        await pilot.pause()
        await pilot.press("escape")
        await pilot.pause()
        await pilot.press("m")
        await pilot.pause()
        pl = app.screen
        await app.workers.wait_for_complete()
        await pilot.pause()
        row = pl.query_one("#placement-progress-row")
        row.display, pl.running = True, True  # the row as a run shows it (the run itself is done: not timing-bound)
        pl._progress(pl.generation, 3, 6, "motors 1,2 at equilibrium 3")  # the longest step text of the pendubot
        await pilot.pause()
        status = pl.query_one("#placement-status", Label)
        assert _text(status) == "3/6 sets: motors 1,2 at equilibrium 3  (escape stops)"
        assert _fits(status) and status.region.right <= 80 and status.region.height == 1


def _wrapped_lines(static) -> int:
    """How many lines a Static's text takes when wrapped to its width (Rich's own wrapping)."""
    from rich.console import Console
    from rich.text import Text

    w = static.content_region.width
    return len(Text(str(static.render())).wrap(Console(width=w), w))


@sync
async def test_model_tab_heading_wraps_and_its_matrices_scroll_by_keys_at_80x24():
    """Issue 27: the Model tab's heading was cut at 80 columns and the W matrix had no way to scroll: the heading
    wraps (every line in the pane's height), the matrices stay unwrapped and scroll with the keys the pane names."""
    from textual.widgets import Static

    from armrank.tui.widgets.model_text import SCROLL_KEYS

    app = make_app(first="pendubot")
    async with app.run_test(size=(80, 24)) as pilot:
        scr = await wait_analysis(pilot)
        await pilot.press("5")
        await pilot.pause()
        head = scr.query_one("#model-head", Static)
        assert head.region.right <= 80 and _wrapped_lines(head) > len(str(head.render()).splitlines())  # it did wrap
        assert head.size.height == _wrapped_lines(head)  # and every wrapped line is drawn
        assert "joints: z1_1 = theta1" in str(head.render()) and SCROLL_KEYS in str(head.render())
        body = str(scr.query_one("#model-text", Static).render())
        w_row = max(len(line) for line in body.splitlines())
        pane = scr.query_one("#model-scroll")
        assert w_row > 80 and pane.max_scroll_x > 0  # W is wider than the screen, whole
        await pilot.press("tab")
        await pilot.pause()
        assert scr.focused is pane
        await pilot.press("right", "right")
        await pilot.pause()
        assert pane.scroll_x == 2
        await pilot.press("ctrl+pagedown")
        await pilot.pause()
        assert pane.max_scroll_x < 2 + 70 and pane.scroll_x == pane.max_scroll_x  # a page sideways: to W's right edge
        await pilot.press("ctrl+pageup", "left", "left")
        await pilot.pause()
        assert pane.scroll_x == 0
        await pilot.press("3", "tab")  # the rank tests: C0 and O0 drawn whole in a pane that scrolls, the same keys named
        await pilot.pause()
        ranks = scr.query_one("#ranks-scroll")
        assert scr.focused is ranks and str(scr.query_one("#ranks-text", Static).render()).startswith(SCROLL_KEYS)


@sync
async def test_comparison_table_keeps_the_reference_column_and_scrolls_sideways_at_80x24():
    """At the origin and at q = pi/2, 0 (wider cells: "50 digits / staircase") the reference column is on
    screen; the columns beyond the screen scroll with left/right in the summary pane, the row names and the
    reference column staying."""
    from textual.widgets import DataTable

    app = make_app(first="pendubot")
    async with app.run_test(size=(80, 24)) as pilot:
        scr = await wait_analysis(pilot)
        table = scr.query_one("#summary-table", DataTable)

        def ref_in_sight() -> bool:
            cols = table.ordered_columns
            return str(cols[1].label) == "reference (exact)" and \
                table.region.x + sum(c.get_render_width(table) for c in cols[:2]) <= 80

        assert ref_in_sight()
        await pilot.press("o")
        await pilot.pause()
        inp = app.screen.query_one("#op-input")
        inp.focus()
        inp.value = "q=pi/2,0"
        await pilot.press("enter")
        scr = await wait_analysis(pilot)
        assert scr.analysis.point.label == "q=1.5708,0"
        assert ref_in_sight() and table.fixed_columns == 2
        assert table.max_scroll_x > 0  # "modified linear" is beyond 80 columns here
        await pilot.press("tab")
        await pilot.pause()
        assert scr.focused is scr.query_one("#summary-scroll")
        await pilot.press("ctrl+pagedown")
        await pilot.pause()
        assert table.scroll_x == table.max_scroll_x
        assert ref_in_sight()  # scrolled to the last technique, the reference still beside the row names
        last = table.ordered_columns[-1]
        assert str(last.label) == "modified linear" and table.virtual_size.width - table.scroll_x <= table.size.width
        await pilot.press("left")
        await pilot.pause()
        assert table.scroll_x == table.max_scroll_x - 1
