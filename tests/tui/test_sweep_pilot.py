"""Pilot tests: open a URDF file in the app, and the sweep view (pick a coordinate and a range, run
the sweep in a worker, read the plot and the summary)."""

import asyncio
import math

import numpy as np
import pytest

pytest.importorskip("textual")

from tuihelp import export_through_dialog, make_app, sync, wait_analysis


@pytest.fixture()
def urdf2(tmp_path):
    from armrank.core.arms.urdf import planar_chain_urdf

    p = tmp_path / "p2.urdf"
    p.write_text(planar_chain_urdf(2))
    return str(p)


async def wait_sweep(pilot, timeout: float = 60.0):
    from armrank.tui.screens.sweep import SweepScreen

    loop = asyncio.get_running_loop()
    end = loop.time() + timeout
    while loop.time() < end:
        await pilot.pause(0.05)
        scr = pilot.app.screen
        if isinstance(scr, SweepScreen) and not scr.running and scr.result is not None:
            await pilot.app.workers.wait_for_complete()
            await pilot.pause()
            return scr
    raise AssertionError(f"sweep did not finish within {timeout} s")


@sync
async def test_open_urdf_and_sweep_the_elbow(urdf2):
    from textual.widgets import Input, Select, Static

    from armrank.core.analysis.request import Request
    from armrank.core.sweep.grid import SweepOptions
    from armrank.core.sweep.run import run_sweep
    from armrank.tui.screens.sweep import SweepScreen
    from armrank.tui.widgets.verdicts import TechniqueColumn

    app = make_app(target=urdf2)
    async with app.run_test(size=(110, 40)) as pilot:
        scr = await wait_analysis(pilot)
        assert scr.analysis.model.name == "planar_chain" and scr.analysis.model.n == 2
        assert scr.query_one("#col-reference", TechniqueColumn).verdict == ("controllable", "observable")
        await pilot.press("5")  # the model tab of a numeric chain: W and X at the point, no symbolic terms
        await pilot.pause()
        assert "numeric model" in str(scr.query_one("#model-head", Static).render())
        await pilot.press("s")
        await pilot.pause()
        sw = app.screen
        assert isinstance(sw, SweepScreen)
        sw.query_one("#sweep-axis", Select).value = "q2"
        sw.query_one("#sweep-count", Input).value = "abc"
        await pilot.press("ctrl+r")
        await pilot.pause()
        assert "'abc' is not an integer" in str(sw.query_one("#sweep-error").render())
        sw.query_one("#sweep-count", Input).value = "13"
        sw.query_one("#sweep-to", Input).value = "9**9**9**9"  # the one number parser: refused at once, in the screen's words
        await pilot.press("ctrl+r")
        await pilot.pause()
        assert str(sw.query_one("#sweep-error").render()).startswith("swept q2: '9**9**9**9': the exponent 9 is out of range")
        sw.query_one("#sweep-to", Input).value = "pi"
        sw.query_one("#sweep-metric", Select).value = "lel_sigma_min"
        await pilot.press("ctrl+r")
        sw = await wait_sweep(pilot)
        assert sw.result.done == 13 and not sw.result.interrupted
        # the numbers on the screen are the core's: the same sweep on the command-line path
        want = run_sweep(Request(urdf2), ["q2=-pi:pi:13"], SweepOptions(techniques=("reference",)))
        key, y = sw.plotted
        assert key == "lel_sigma_min"
        assert np.allclose(y, want.grid("lel_sigma_min"), rtol=1e-12, atol=1e-15)
        plot = str(sw.query_one("#sweep-plot", Static).render())
        summary = str(sw.query_one("#sweep-summary", Static).render())
        assert "·" in plot and "█" in plot  # singular columns on the floor, the rest drawn as bars
        assert "at q2 = -3.142, 0, 3.142" in summary  # J(q) loses rank with the arm stretched or folded
        # switching the plotted margin redraws from the same sweep
        sw.query_one("#sweep-metric", Select).value = "ctrb_pbh"
        await pilot.pause()
        assert sw.plotted[0] == "ctrb_pbh"
        assert np.allclose(sw.plotted[1], want.grid("ctrb_pbh", "reference"), rtol=1e-9)
        await pilot.press("escape")
        await pilot.pause()
        assert app.screen is scr
        await pilot.press("ctrl+q")
    assert app.return_code == 0


@pytest.mark.slow  # 4-10 s: make test stays well under 10 minutes on CI; make test-slow (CI) runs it
@sync
async def test_sweep_of_the_pendubot_family_and_stop():
    """Only joint 1 driven: q2 is solved on every point; stopping keeps what is done."""
    from textual.widgets import Input, Select

    from armrank.tui.screens.sweep import SweepScreen

    app = make_app()
    async with app.run_test(size=(110, 40)) as pilot:
        from armrank.core.arms.presets import all_presets

        idx = [p.name for p in all_presets()].index("pendubot")
        await pilot.press(*(["down"] * idx), "enter")
        scr = await wait_analysis(pilot)
        assert scr.analysis.model.name == "pendubot"
        assert scr.analysis.io.actuated == [0]  # the preset's own motor: joint 1 only
        await pilot.press("s")
        await pilot.pause()
        sw = app.screen
        assert isinstance(sw, SweepScreen)
        sw.query_one("#sweep-count", Input).value = "9"
        assert sw.query_one("#sweep-axis", Select).value == "q1"
        await pilot.press("ctrl+r")
        sw = await wait_sweep(pilot)
        for p in sw.result.points:  # link 2 hangs down on the whole family (q1 + q2 = 0)
            assert p.equilibrium and abs(math.remainder(float(p.q[0] + p.q[1]), 2 * math.pi)) < 1e-9
        y = sw.plotted[1]
        assert y[2] < 1e-9 and y[6] < 1e-9 and np.delete(y, [2, 6]).min() > 1e-3  # q1 = -pi/2, pi/2
        # a long sweep, stopped at once: the screen keeps the points done and says so
        sw.query_one("#sweep-count", Input).value = "2001"
        await pilot.press("ctrl+r")
        await pilot.pause(0.3)
        await pilot.press("escape")
        sw = await wait_sweep(pilot)
        assert sw.result.interrupted and 0 < sw.result.done < 2001
        assert "stopped" in str(sw.query_one("#sweep-summary").render())
        assert isinstance(app.screen, SweepScreen)


async def _sweep_and_export(pilot, tmp_path, names):
    """Pendubot with l2 edited in the Parameters tab, a 31-point sweep of q1, then ctrl+s to each name."""
    from textual.widgets import Input

    from armrank.core.arms.presets import all_presets

    app = pilot.app
    await pilot.press(*(["down"] * [p.name for p in all_presets()].index("pendubot")), "enter")
    scr = await wait_analysis(pilot)
    await pilot.press("6")
    inp = scr.query_one(f"#param-{scr.param_names.index('l2')}")
    inp.focus()
    inp.value = "0.45"
    await pilot.press("enter")
    await wait_analysis(pilot)
    scr.set_focus(None)  # out of the value field, where s would be typed
    await pilot.press("s")
    await pilot.pause()
    sw = app.screen
    sw.query_one("#sweep-count", Input).value = "31"
    await pilot.press("ctrl+r")
    sw = await wait_sweep(pilot)
    stages = {}
    for name in names:
        await export_through_dialog(pilot, "ctrl+s", tmp_path / name)
        assert app.last_export == str(tmp_path / name) and app.screen is sw
        stages[name] = app.last_export_stages
    return sw, stages


@pytest.mark.slow  # 4-10 s: make test stays well under 10 minutes on CI; make test-slow (CI) runs it
@sync
async def test_sweep_exports_its_grid_as_the_command_line_does(tmp_path):
    """The grid exported from the sweep view is byte for byte the one `armrank sweep` writes for the same
    arm and grid (the command shown under the plot): here computed in process with that command's options."""
    from armrank.core.analysis.request import Request
    from armrank.core.sweep.grid import SweepOptions
    from armrank.core.sweep.run import run_sweep
    from armrank.reports.sweep import write_sweep

    app = make_app(export_dir=str(tmp_path))
    async with app.run_test(size=(120, 40)) as pilot:
        sw, stages = await _sweep_and_export(pilot, tmp_path, ["tui.json"])
        command = sw.command
    assert stages["tui.json"] == ["writing the grid"]
    assert command == ("armrank sweep pendubot --set l2=0.45 --set lc2=0.15 --over q1=-pi:pi:31 --actuated 1 "
                       "--sensed q1,q2 --at origin --technique reference --staircase every -o pendubot-sweep.json")
    # that command's options, as cli/main.py's sweep builds them
    recipe = Request("pendubot", sets=(("l2", "0.45"), ("lc2", "0.15")), actuated="1", sensed="q1,q2", at="origin")
    res = run_sweep(recipe, ["q1=-pi:pi:31"], SweepOptions(techniques=("reference",)))
    write_sweep(res, str(tmp_path / "cli.json"))
    assert (tmp_path / "tui.json").read_bytes() == (tmp_path / "cli.json").read_bytes()


@pytest.mark.slow
def test_sweep_grid_and_report_match_the_command_line_run(tmp_path):
    """The shown command, run as a user would, with --report: the same grid bytes and the same HTML
    report bytes (figures and tables); the PDF is that report typeset."""
    import shlex

    from conftest import run_cli

    async def run():
        app = make_app(export_dir=str(tmp_path))
        async with app.run_test(size=(120, 40)) as pilot:
            sw, _ = await _sweep_and_export(pilot, tmp_path, ["tui.json", "tui.html", "tui.pdf"])
            return sw.command

    command = asyncio.run(run())
    words = shlex.split(command)[2:]
    words[words.index("-o") + 1] = str(tmp_path / "cli.json")
    r = run_cli("sweep", *words, "--report", str(tmp_path / "cli.html"))
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "tui.json").read_bytes() == (tmp_path / "cli.json").read_bytes()
    html = (tmp_path / "tui.html").read_text()
    assert html == (tmp_path / "cli.html").read_text()
    assert html.count("<img") == 3 and "Sweep of pendubot over q1" in html
    from pypdf import PdfReader

    text = "".join(p.extract_text() for p in PdfReader(tmp_path / "tui.pdf").pages)
    assert "pendubot" in text
