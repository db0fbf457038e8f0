"""SVG snapshots of the dialogs whose look is the point (issue 27): the operating-point dialog at 80x24 with
its buttons, hint and message in sight, opened on the current point; the check boxes of the inputs and
outputs dialog reading [x] and [ ].  Update with ``pytest tests/tui/test_dialog_snapshots.py --snapshot-update``
after looking at the SVGs."""

import pytest

pytest.importorskip("textual")
pytest.importorskip("pytest_textual_snapshot")

from tuihelp import make_app, wait_analysis


def _pendubot_then(*keys, typed: str | None = None):
    async def run_before(pilot):
        await wait_analysis(pilot)
        for k in keys:
            await pilot.press(k)
            await pilot.pause()
            await pilot.app.workers.wait_for_complete()
        if typed is not None:
            inp = pilot.app.screen.query_one("#op-input")
            inp.focus()
            inp.value = typed
            await pilot.press("enter")
        await pilot.pause()

    return run_before


def test_point_dialog_80x24_on_an_equilibrium(snap_compare):
    """Opened on equilibrium 3 (up-up): highlighted, its coordinates in the field, Apply naming it."""
    async def run_before(pilot):
        await _pendubot_then("o")(pilot)
        for k in ("down", "down", "down", "down", "enter"):
            await pilot.press(k)
        await wait_analysis(pilot)
        await _pendubot_then("o")(pilot)

    assert snap_compare(make_app(first="pendubot", show_timings=False), terminal_size=(80, 24), run_before=run_before)


def test_point_dialog_80x24_wrong_count(snap_compare):
    """Three values for two joints: the message, in sight above the buttons."""
    assert snap_compare(make_app(first="pendubot", show_timings=False), terminal_size=(80, 24),
                        run_before=_pendubot_then("o", typed="1,2,3"))


def test_io_dialog_boxes(snap_compare):
    assert snap_compare(make_app(first="pendubot", show_timings=False), terminal_size=(80, 24), run_before=_pendubot_then("i"))
