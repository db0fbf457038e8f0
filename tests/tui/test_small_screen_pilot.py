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
