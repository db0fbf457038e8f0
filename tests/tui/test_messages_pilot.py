"""The TUI's Messages and reactive state: a results screen's finished or failed run (as its worker posts it)
updates the screen's reactives, its view and the App; a superseded run's is discarded; the digits are clamped."""

import pytest

pytest.importorskip("textual")

from tuihelp import make_app, sync, wait_analysis


def _context(scr) -> str:
    return str(scr.query_one("#context").render())


@sync
async def test_a_finished_analysis_updates_the_reactives_the_view_and_the_app():
    from armrank.core.analysis.pipeline import Request, run
    from armrank.tui.screens.results import ResultsScreen

    app = make_app()
    async with app.run_test(size=(120, 40)) as pilot:
        await pilot.press("enter")  # scara
        scr = await wait_analysis(pilot)
        assert scr.analysis.model.name == "scara" and scr.latency_ms > 0 and app.last_latency_ms == scr.latency_ms
        other = run(Request("two-link"))
        scr.running = True  # the busy flag shows the progress row
        assert scr.query_one("#progress-row").display
        scr.post_message(ResultsScreen.AnalysisFinished(scr.generation, other, 4321.0))
        await wait_analysis(pilot)
        assert scr.analysis is other.analysis and scr.arm is other.arm and scr.latency_ms == 4321.0
        assert not scr.running and not scr.query_one("#progress-row").display
        assert _context(scr).startswith("two-link") and "(4321 ms)" in _context(scr)
        assert app.last_latency_ms == 4321.0  # the App heard it (AnalysisFinished bubbles up)
        # a superseded run (an older generation) is discarded: the screen, its view and the App keep the last
        scr.post_message(ResultsScreen.AnalysisFinished(scr.generation - 1, run(Request("scara")), 7.0))
        await pilot.pause()
        await pilot.pause()
        assert scr.analysis is other.analysis and scr.latency_ms == 4321.0 and app.last_latency_ms == 4321.0
        assert _context(scr).startswith("two-link")


@sync
async def test_a_failed_run_says_why_and_a_stale_failure_is_ignored():
    from armrank.core.errors import InputError
    from armrank.tui.screens.results import ResultsScreen

    app = make_app()
    async with app.run_test(size=(120, 40)) as pilot:
        await pilot.press("enter")
        scr = await wait_analysis(pilot)
        scr.post_message(ResultsScreen.AnalysisFailed(scr.generation - 1, InputError("at", "stale")))
        await pilot.pause()
        assert "analysis failed" not in _context(scr)
        scr.running = True
        scr.post_message(ResultsScreen.AnalysisFailed(scr.generation, InputError("at", "'q=x' is not a point", "origin")))
        await pilot.pause()
        assert not scr.running and not scr.query_one("#progress-row").display
        assert _context(scr) == "analysis failed: operating point: 'q=x' is not a point (allowed: origin)"


@sync
async def test_digits_are_reactive_and_clamped():
    from armrank.reports.terminal import DEFAULT_DIGITS, MAX_DIGITS, MIN_DIGITS

    app = make_app()
    async with app.run_test(size=(120, 40)) as pilot:
        await pilot.press("enter")
        scr = await wait_analysis(pilot)
        before = str(scr.query_one("#ranks-text").render())
        await pilot.press("plus")
        await pilot.pause()
        assert scr.digits == DEFAULT_DIGITS + 1 and str(scr.query_one("#ranks-text").render()) != before  # shown again
        scr.digits = 99
        assert scr.digits == MAX_DIGITS
        scr.digits = -5
        assert scr.digits == MIN_DIGITS
