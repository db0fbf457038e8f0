"""The sweep view's 2-D map: a second axis typed in the --over grammar gives a half-block map with the rank-loss
lines marked; the summary names the lines."""

import pytest

pytest.importorskip("textual")

from tuihelp import make_app, sync


async def _run(pilot, scr) -> None:
    """Run the sweep view's sweep and wait until it is done."""
    scr.action_run()
    for _ in range(400):
        await pilot.pause(0.05)
        if not scr.running:
            break
    await pilot.app.workers.wait_for_complete()
    await pilot.pause()


@sync
async def test_two_axis_sweep_draws_a_map_with_the_singular_lines():
    from textual.widgets import Input, Select, Static

    from armrank.core.analysis.request import Request
    from armrank.core.arms.targets import load_model
    from armrank.tui.screens.sweep import SweepScreen

    app = make_app(show_timings=False)
    async with app.run_test(size=(100, 40)) as pilot:
        model = load_model("planar-chain", n=2)
        await app.push_screen(SweepScreen(model, [0, 1], ["q1", "q2", "ee"], "origin", Request("planar-chain", n=2)))
        await pilot.pause()
        scr = app.screen
        scr.query_one("#sweep-metric", Select).value = "lel_sigma_min"
        scr.query_one("#sweep-count", Input).value = "21"
        scr.query_one("#sweep-over2", Input).value = "q2=-pi:pi:21"
        await pilot.pause()
        await _run(pilot, scr)
        assert scr.result is not None and scr.result.shape == (21, 21)
        plot = str(scr.query_one("#sweep-plot", Static).render())
        rows = [r for r in plot.splitlines() if "│" in r or "┤" in r]
        assert sum(1 for r in rows if r.count("×") >= 20) == 0  # q2 runs across: the singular lines are columns
        cols = [c for c in range(len(rows[0])) if all(c < len(r) and r[c] == "×" for r in rows)]
        assert len(cols) >= 3  # q2 = -pi, 0, pi: det J = l1 l2 sin q2 = 0
        summary = str(scr.query_one("#sweep-summary", Static).render())
        assert "along the whole line(s) q2 = -3.142, 0, 3.142" in summary


@sync
async def test_the_map_example_runs_with_the_default_points_and_a_refusal_says_what_fits():
    """Issue 27: the example beside "map over" (then q2=-pi:pi:41) was refused with the default 61 points."""
    from textual.widgets import Input, Label

    from armrank.core.analysis.request import Request
    from armrank.core.arms.targets import load_model
    from armrank.tui.screens.sweep import MAX_TUI_POINTS, SweepScreen

    app = make_app(show_timings=False)
    async with app.run_test(size=(80, 24)) as pilot:
        model = load_model("planar-chain", n=2)
        await app.push_screen(SweepScreen(model, [0, 1], ["q1", "q2", "ee"], "origin", Request("planar-chain", n=2)))
        await pilot.pause()
        scr = app.screen
        over2 = scr.query_one("#sweep-over2", Input)
        over2.value = str(over2.placeholder)
        scr.query_one("#sweep-count", Input).value = "61"  # the default
        scr.action_run()
        await pilot.pause()
        assert str(scr.query_one("#sweep-error", Label).render()) == ""
        assert scr.query_one("#sweep-progress").total == 61 * 31 <= MAX_TUI_POINTS  # started (it may be done already)
        if scr.running:
            await pilot.press("escape")  # stops it (a quiet machine may have finished it already)
        await app.workers.wait_for_complete()
        await pilot.pause()
        over2.value = "q2=-pi:pi:41"
        scr.action_run()
        await pilot.pause()
        assert str(scr.query_one("#sweep-error", Label).render()) == (
            "points: 61 x 41 = 2501 points (allowed: 1..2001 here: fewer per axis, e.g. 44 x 44; the command line takes more)")


@sync
async def test_a_map_of_an_under_actuated_arm_says_its_points_without_verdict_are_blank_cells():
    """Found in tmux (issue 27's note): the pendubot's map said "no verdicts (blank columns)" of its many points
    that are not equilibria; on a map they are cells, on a 1-D plot columns."""
    from textual.widgets import Input, Static

    from armrank.core.analysis.request import Request
    from armrank.core.arms.targets import load_model
    from armrank.tui.screens.sweep import SweepScreen

    app = make_app(show_timings=False)
    async with app.run_test(size=(100, 40)) as pilot:
        model = load_model("pendubot")
        await app.push_screen(SweepScreen(model, [0], ["q1", "q2"], "origin", Request("pendubot")))
        await pilot.pause()
        scr = app.screen
        scr.query_one("#sweep-count", Input).value = "5"
        scr.query_one("#sweep-over2", Input).value = "q2=-pi:pi:5"
        await pilot.pause()
        await _run(pilot, scr)
        assert scr.result is not None and scr.result.shape == (5, 5)
        summary = str(scr.query_one("#sweep-summary", Static).render())
        assert "are not equilibria: no verdicts (blank cells)" in summary, summary
