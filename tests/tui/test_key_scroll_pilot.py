"""Panes scroll by every key of a burst (issue 27, "fast hands"): ten arrows that arrive together move ten cells.

Textual's own scroll actions defer their step past the next refresh, so a burst aimed ten times at the same cell
(tmux: ``send-keys Right`` x10 on the Model tab moved it 1 cell).  The keys here are handled back to back with no
refresh between them, as a burst is."""

import asyncio

import pytest

pytest.importorskip("textual")

from tuihelp import make_app, wait_analysis


def test_a_burst_of_arrows_moves_the_model_pane_and_the_summary_table_a_cell_each():
    async def run() -> None:
        app = make_app(first="pendubot", show_timings=False)
        async with app.run_test(size=(80, 24)) as pilot:
            scr = await wait_analysis(pilot)
            await pilot.press("5")
            await pilot.pause()
            pane = scr.query_one("#model-scroll")
            pane.focus()
            await pilot.pause()
            assert pane.max_scroll_x >= 12, pane.max_scroll_x  # W of the pendubot is wider than 80 columns
            for _ in range(10):
                pane.action_scroll_right()
            await pilot.pause()
            assert pane.scroll_x == 10
            for _ in range(3):
                pane.action_scroll_left()
            for _ in range(4):
                pane.action_scroll_down()
            await pilot.pause()
            assert (pane.scroll_x, pane.scroll_y) == (7, 4)
            pane.action_page_right()
            await pilot.pause()
            assert pane.scroll_x == min(pane.max_scroll_x, 7 + pane.scrollable_content_region.width)

            await pilot.press("1")
            await pilot.pause()
            summary = scr.query_one("#summary-scroll")
            table = scr.query_one("#summary-table")
            summary.focus()
            await pilot.pause()
            if table.max_scroll_x >= 3:  # the technique columns scroll where they do not fit
                for _ in range(3):
                    summary.action_scroll_right()
                await pilot.pause()
                assert table.scroll_x == 3

    asyncio.run(run())
