"""The arm drawn in the terminal (tui/widgets/armcanvas.py): the preview pane of the arm list, the drawing in the
results screen (with a lost mode's ghost) and the editor's live drawing; pilot tests and snapshots at 80x24 and
120x40."""

import numpy as np
import pytest

pytest.importorskip("textual")
pytest.importorskip("pytest_textual_snapshot")

from tuihelp import make_app, sync, wait_analysis

from armrank.core.arms.targets import load_model
from armrank.reports.armdraw import Marks
from armrank.tui.widgets.armcanvas import render_arm

SIZES = [(80, 24), (120, 40)]
SIZE_IDS = ["80x24", "120x40"]


def _texts(strips) -> list[str]:
    return [s.text for s in strips]


def test_canvas_marks_motors_sensors_and_ghosts_by_glyph():
    """The meaning is in the glyphs (● motor, ○ passive, ◇ sensed, dotted ghost), so NO_COLOR loses nothing."""
    m = load_model("pendubot")
    plain = _texts(render_arm(m, [0.5, 0.4], Marks(frozenset({0}), ("q1",)), 40, 14))
    text = "\n".join(plain)
    assert text.count("●") == 1 and text.count("○") == 1 and "θ1◇" in text and "θ2" in text and "◆" in text and "g↓" in text
    assert all(len(line) == 40 for line in plain)
    ghost = "\n".join(_texts(render_arm(m, [0.5, 0.4], Marks(frozenset({0})), 40, 14, ghosts=[[1.1, 0.4]])))
    braille = sum(1 for ch in ghost if 0x2800 < ord(ch) <= 0x28FF)
    assert braille > sum(1 for ch in text if 0x2800 < ord(ch) <= 0x28FF)  # the ghost adds dots
    spatial = "\n".join(_texts(render_arm(load_model("scara"), [0.3, 0.5, 0.05], Marks(), 60, 16)))
    assert "above" in spatial and "front" in spatial and "■" not in spatial and "□" in spatial and "g⊗" in spatial


def test_canvas_tip_is_where_the_kinematics_put_it():
    """The tip glyph sits in the cell of the forward kinematics' end effector, wherever the arm is turned."""
    m = load_model("pendubot")
    for q in ([0.0, 0.0], [1.2, -0.7], [2.5, 1.0]):
        lines = _texts(render_arm(m, q, Marks(), 60, 20))
        (row,) = [r for r, line in enumerate(lines) if "◆" in line]
        pose = m.pose(q)
        zs = [*pose.path[:, 2], *pose.coms[:, 2]]
        # the arm is centred vertically: the tip's row follows its height within the drawing's span
        frac = (max(zs) - pose.tip[2]) / max(max(zs) - min(zs), 1e-9)
        assert abs(row - (2 + frac * 15)) <= 2.5, (q, row, frac)


async def _wait_workers(pilot):
    await pilot.app.workers.wait_for_complete()
    await pilot.pause()
    await pilot.pause()


@sync
async def test_preview_follows_the_highlighted_preset():
    from armrank.tui.widgets.armpreview import ArmPreview

    app = make_app(show_timings=False)
    async with app.run_test(size=(80, 24)) as pilot:
        await _wait_workers(pilot)
        pane = app.screen.query_one(ArmPreview)
        assert pane.border_title == "scara" and "R-R-P · spatial · verbatim" in str(pane.query_one("#preview-facts").render())
        await pilot.press(*["down"] * 6)
        await _wait_workers(pilot)
        assert pane.border_title == "pendubot" and "motors 1" in str(pane.query_one("#preview-facts").render())


def test_every_pane_renders_with_no_color(monkeypatch):
    """NO_COLOR puts Textual's monochrome filter on every segment (it needs a style on each): the preview, the
    results drawing and the editor's drawing all render, and the glyphs carry the meaning."""
    from armrank.tui.widgets.armcanvas import ArmCanvas

    monkeypatch.setenv("NO_COLOR", "1")

    @sync
    async def run():
        app = make_app(show_timings=False, first="pendubot")
        async with app.run_test(size=(140, 40)) as pilot:
            await wait_analysis(pilot)
            await _wait_workers(pilot)
            canvas = app.screen.query_one("#summary-arm").query_one(ArmCanvas)
            lines = [canvas.render_line(y).text for y in range(canvas.size.height)]
            assert any("●θ1" in line for line in lines) and any("○θ2" in line for line in lines)
            await pilot.press("escape")
            await _wait_workers(pilot)
            await pilot.press("n")
            await _wait_workers(pilot)
            assert app.is_running

    run()


@sync
async def test_editor_drawing_follows_an_edit():
    from armrank.tui.widgets.armcanvas import ArmCanvas
    from armrank.tui.widgets.armpane import SpecArmPane

    app = make_app(show_timings=False)
    async with app.run_test(size=(120, 40)) as pilot:
        await pilot.press("n")
        await pilot.pause()
        await pilot.press("a", "t")  # R-P
        await _wait_workers(pilot)
        pane = next(p for p in app.screen.query(SpecArmPane) if p.display)
        model = pane.query_one(ArmCanvas)._arm[0]
        assert model.joint_types == ["R", "P"]
        inp = app.screen.query_one("#in-link-length")
        inp.focus()
        await pilot.press("ctrl+a", "ctrl+k", "0", ".", "9")
        await _wait_workers(pilot)
        model2 = pane.query_one(ArmCanvas)._arm[0]
        assert abs(np.linalg.norm(model2.pose([0.0, 0.0]).tip) - 1.4) < 1e-12  # 0.5 + 0.9: the second link lengthened


@sync
async def test_results_show_the_uncontrollable_modes_ghost():
    from armrank.tui.widgets.armcanvas import ArmCanvas
    from armrank.tui.widgets.armpane import ArmPane

    app = make_app(show_timings=False, first="pendubot")
    async with app.run_test(size=(140, 40)) as pilot:
        await wait_analysis(pilot)
        pane = app.screen.query_one("#summary-arm", ArmPane)
        assert pane.display
        _, q, marks, ghosts = pane.query_one(ArmCanvas)._arm
        assert marks.actuated == frozenset({0}) and len(ghosts) == 1 and np.abs(ghosts[0] - q).max() > 0.1
        assert "uncontrollable mode s = 0, Modified linear technique" in str(pane.query_one("#arm-caption").render())


def _before(keys, wait_results=False):
    async def run_before(pilot):
        await _wait_workers(pilot)
        await pilot.press(*keys)
        if wait_results:
            await wait_analysis(pilot)
        await _wait_workers(pilot)

    return run_before


@pytest.mark.parametrize("size", SIZES, ids=SIZE_IDS)
def test_snapshot_preview(snap_compare, size):
    assert snap_compare(make_app(show_timings=False), terminal_size=size, run_before=_before(["down"] * 6))


@pytest.mark.parametrize("size", SIZES, ids=SIZE_IDS)
def test_snapshot_results_drawing(snap_compare, size):
    assert snap_compare(make_app(show_timings=False), terminal_size=size, run_before=_before(["down"] * 6 + ["enter"], True))


@pytest.mark.parametrize("size", SIZES, ids=SIZE_IDS)
def test_snapshot_editor_drawing(snap_compare, size):
    assert snap_compare(make_app(show_timings=False), terminal_size=size, run_before=_before(["n", "a", "a", "t", "m"]))
