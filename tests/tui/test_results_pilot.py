"""Pilot tests: open a preset from the first screen, read the verdicts from the widgets, change
what is actuated and the operating point, edit a parameter, export a file."""

import os

import pytest

pytest.importorskip("textual")

from tuihelp import export_through_dialog, make_app, sync, wait_analysis


def _core(target, **kw):
    from armrank.core.analysis.pipeline import build_analysis

    return build_analysis(target, **kw)


def _summary_cell(scr, row, tid):
    from textual.widgets import DataTable

    return str(scr.query_one("#summary-table", DataTable).get_cell(row, tid))


@sync
async def test_open_scara_and_read_verdicts():
    from armrank.tui.widgets.verdicts import TechniqueColumn

    app = make_app()
    async with app.run_test(size=(100, 30)) as pilot:
        await pilot.press("enter")  # scara is the first preset
        scr = await wait_analysis(pilot)
        cols = {c.tid: c.verdict for c in scr.query(TechniqueColumn)}
        # the SCARA has a prismatic joint: the linear technique does not apply (Remark 2)
        assert cols == {"linearization": ("controllable", "observable"), "linear": ("n/a", "n/a"),
                        "modified_linear": ("controllable", "observable"), "reference": ("controllable", "observable")}
        assert _summary_cell(scr, "rank C0", "reference") == "6 / 6"
        assert "yes" in _summary_cell(scr, "controllable", "reference")
        assert _summary_cell(scr, "applicable", "linear") == "no"
        # the numbers on the screen are the core's: max|B0 - ref| of the linearization
        a = _core("scara")
        lin = next(c for c in a.comparisons if c.technique == "linearization")
        assert _summary_cell(scr, "max|B0-ref|", "linearization") == f"{lin.max_abs_diff_B0:.4g}"  # as the CLI table
        assert lin.max_abs_diff_B0 > 1  # the dropped inertial coupling is visible, not rounding
        from textual.widgets import Static

        why = str(scr.query_one("#why", Static).render())
        assert "• linearization: controllable, observable (agrees)" in why
        assert "changed: " + "; ".join(lin.dropped) in why and "coupling in B2 lost" in why
        # the audit tab lists the printed-vs-computed rows, with the known mismatch of eq. (37)
        from textual.widgets import DataTable

        audit = scr.query_one("#audit-table", DataTable)
        assert audit.row_count == len(a.audit) >= 10
        rows = [[str(c) for c in audit.get_row_at(i)] for i in range(audit.row_count)]
        assert ["(37)", "modified linear", "B0"] in [r[:3] for r in rows if r[4] == "NO"]
        await pilot.press("ctrl+q")
    assert app.return_code == 0


@sync
async def test_two_link_io_change_turns_reference_uncontrollable():
    """Two-link with no motor at all: nothing is controllable; the widgets must say so."""
    from armrank.tui.widgets.verdicts import TechniqueColumn

    app = make_app()
    async with app.run_test(size=(100, 30)) as pilot:
        await pilot.press("down", "enter")
        scr = await wait_analysis(pilot)
        assert scr.analysis.model.name == "two-link"
        assert scr.query_one("#col-reference", TechniqueColumn).verdict == ("controllable", "observable")
        await pilot.press("i")
        await pilot.pause()
        # the actuated list has focus: untick both joints, apply
        await pilot.press("space", "down", "space", "ctrl+s")
        scr = await wait_analysis(pilot)
        assert scr.analysis.io.actuated == []
        want = _core("two-link", actuated="none").techniques["reference"]
        assert want.controllability.rank == 0
        assert scr.query_one("#col-reference", TechniqueColumn).verdict == ("uncontrollable", "observable")
        assert _summary_cell(scr, "rank C0", "reference") == f"0 / {want.controllability.required}"


@sync
async def test_parameter_edit_reanalyses_without_rederiving():
    app = make_app()
    async with app.run_test(size=(100, 30)) as pilot:
        await pilot.press("enter")
        scr = await wait_analysis(pilot)
        kernels = scr.arm.model.kernels
        await pilot.press("6")
        inp = scr.query_one("#param-" + str(scr.param_names.index("m3")))
        inp.focus()
        await pilot.pause()
        inp.value = "abc"
        await pilot.pause()
        err = scr.query_one("#param-err-" + str(scr.param_names.index("m3")))
        assert "m3: 'abc' is not a number" in str(err.render())
        inp.value = "-1"
        await pilot.pause()
        assert "must be positive" in str(err.render()) and "> 0" in str(err.render())
        inp.value = "0.6"
        await pilot.press("enter")
        scr = await wait_analysis(pilot)
        assert scr.last.built is False and scr.last.compiled is False  # the derived model and its kernels were reused
        assert scr.arm.model.kernels is kernels and scr.analysis.model.kernels is kernels
        # the operating point input doubles with m3 (X3 = -m3 g): computed, shown
        a = _core("scara", sets={"m3": "0.6"})
        assert scr.analysis.point.u[2] == pytest.approx(a.point.u[2])
        assert abs(a.point.u[2] - 2 * _core("scara").point.u[2]) < 1e-12


@sync
async def test_typed_operating_point():
    app = make_app()
    async with app.run_test(size=(100, 30)) as pilot:
        await pilot.press("down", "enter")
        await wait_analysis(pilot)
        await pilot.press("o")
        await pilot.pause()
        from textual.widgets import Input

        inp = app.screen.query_one("#op-input", Input)
        inp.focus()
        inp.value = "q=1,x"
        await pilot.press("enter")
        await pilot.pause()
        assert "cannot read" in str(app.screen.query_one("#op-error").render())
        inp.value = "q=0,,0"  # an empty coordinate is refused, in the dialog's words (not the command line's --at)
        await pilot.press("enter")
        await pilot.pause()
        assert str(app.screen.query_one("#op-error").render()).startswith("operating point: cannot read 'q=0,,0': coordinate 2 is empty")
        inp.value = "q=pi/2,0"
        await pilot.press("enter")
        scr = await wait_analysis(pilot)
        assert scr.analysis.point.q == pytest.approx([1.5707963267948966, 0.0])
        assert scr.analysis.point.label == "q=1.5708,0"


@pytest.mark.slow  # 4-10 s: make test stays well under 10 minutes on CI; make test-slow (CI) runs it
@sync
async def test_export_json_html_and_pdf(tmp_path):
    import json

    app = make_app(export_dir=str(tmp_path))
    async with app.run_test(size=(100, 30)) as pilot:
        await pilot.press("enter")
        scr = await wait_analysis(pilot)
        stages = {}
        for name in ("scara.json", "scara.html", "scara.pdf"):
            await export_through_dialog(pilot, "e", tmp_path / name)
            assert app.last_export == str(tmp_path / name)
            assert app.screen is scr  # the export dialog closes when the file is written
            stages[name] = app.last_export_stages
        # the export dialog said what it was doing
        assert stages["scara.pdf"] == ["rendering PDF", "typesetting the PDF (WeasyPrint)"]
        assert stages["scara.html"] == ["rendering HTML"]
        # an unknown format keeps the dialog open with the reason, not a file and not a traceback
        await pilot.press("e")
        await pilot.pause()
        app.screen.query_one("#path-input").value = str(tmp_path / "scara.docx")
        await pilot.press("enter")
        await app.workers.wait_for_complete()
        await pilot.pause()
        assert "unknown report format '.docx'" in str(app.screen.query_one("#path-error").render())
        assert not (tmp_path / "scara.docx").exists()
        await pilot.press("escape")
        await pilot.pause()
        assert scr is app.screen
    d = json.loads((tmp_path / "scara.json").read_text())
    a = d["analyses"][0] if "analyses" in d else d
    assert a["techniques"]["linear"]["applicable"] is False
    assert "<html" in (tmp_path / "scara.html").read_text().lower()
    from pypdf import PdfReader

    text = "".join(p.extract_text() for p in PdfReader(tmp_path / "scara.pdf").pages)
    assert "III. SCARA ROBOTIC ARM" in text.upper() and "COMPARISON OF RESULTS" in text.upper()


def test_cancel_an_export_in_progress_keeps_the_old_file(tmp_path, monkeypatch):
    """The same as the slow test below with a typesetting step that waits until the dialog is gone
    (WeasyPrint's layout cannot be interrupted: its bytes come back after the cancel, and are dropped)."""
    import threading

    from armrank.reports import render

    layout = threading.Event()

    def slow_pdf(html, cancel=None):
        layout.wait(30)
        return b"%PDF-NEW"

    monkeypatch.setattr(render, "html_to_pdf", slow_pdf)
    _cancel_pdf_export(tmp_path, after_escape=layout.set)


@pytest.mark.slow
def test_cancel_a_real_pdf_export_keeps_the_old_file(tmp_path):
    """In a fresh interpreter: after the slow set's placement pilot, in the same process, the export dialog
    did not open (CI rehearsals, twice; not found yet: an issue-13 note); the scenario itself is the user's."""
    import subprocess
    import sys

    here = os.path.dirname(os.path.abspath(__file__))
    code = ("import sys, pathlib; sys.path[:0] = [sys.argv[1], sys.argv[2]]\n"
            "from test_results_pilot import _cancel_pdf_export\n"
            "_cancel_pdf_export(pathlib.Path(sys.argv[3]))\n")
    r = subprocess.run([sys.executable, "-c", code, here, os.path.dirname(here), str(tmp_path)],
                       capture_output=True, text=True, timeout=300, env=dict(os.environ, PYTHONSAFEPATH="1"))
    assert r.returncode == 0, r.stdout + r.stderr


@sync
async def _cancel_pdf_export(tmp_path, after_escape=lambda: None):
    """e, a PDF path, then escape while the dialog shows "typesetting the PDF": the dialog closes
    at once saying "cancelled", and the file of that name is the old one, with no temporary file left."""
    import asyncio

    from armrank.tui.screens.modals import ExportScreen

    old = tmp_path / "scara.pdf"
    old.write_bytes(b"OLD")
    app = make_app(export_dir=str(tmp_path))
    async with app.run_test(size=(100, 30)) as pilot:
        await pilot.press("enter")
        scr = await wait_analysis(pilot)
        await pilot.press("e")
        await pilot.pause()
        app.screen.query_one("#path-input").value = str(old)
        await pilot.press("enter")
        for _ in range(600):  # the path prompt closes, then the export dialog opens (a refresh or two; more under load)
            await pilot.pause()
            if isinstance(app.screen, ExportScreen):
                break
            await asyncio.sleep(0.05)
        dialog = app.screen
        assert isinstance(dialog, ExportScreen)
        for _ in range(2400):  # until the dialog shows the PDF stage (the HTML before it takes seconds under load)
            if "typesetting" in str(dialog.query_one("#export-stage").render()):
                break
            await asyncio.sleep(0.05)
        assert str(dialog.query_one("#export-stage").render()) == "typesetting the PDF (WeasyPrint)…"
        await pilot.press("escape")
        for _ in range(100):  # closed at once: the next refreshes, not the end of the layout (seconds)
            await pilot.pause()
            if app.screen is scr:
                break
        assert app.screen is scr
        assert any(n.title == "cancelled" and "not written" in n.message for n in app._notifications)
        after_escape()
        await app.workers.wait_for_complete()  # the layout in flight ends; its result is dropped
        await pilot.pause()
    assert old.read_bytes() == b"OLD"
    assert [p.name for p in tmp_path.iterdir()] == ["scara.pdf"]
    assert app.last_export is None


@sync
async def test_pendubot_opens_with_its_own_motor():
    """A preset's default actuation (pendubot: joint 1 only) is what the TUI analyses, as the CLI does."""
    app = make_app()
    async with app.run_test(size=(100, 30)) as pilot:
        await pilot.press(*["down"] * 6, "enter")
        scr = await wait_analysis(pilot)
        assert scr.analysis.model.name == "pendubot"
        assert list(scr.analysis.io.actuated) == [0]
        assert scr.analysis.techniques["reference"].B0.shape == (4, 1)


@pytest.mark.slow  # 4-10 s: make test stays well under 10 minutes on CI; make test-slow (CI) runs it
@sync
async def test_tab_keys_work_after_focus_moves_into_a_tab():
    """The reproduction of issue 13: scara, 2, Tab, Tab, 1 must show the Summary again; and every
    key 1..6 reaches its tab from inside the Techniques cards."""
    from textual.widgets import TabbedContent

    from armrank.tui.screens.results import TABS
    from armrank.tui.widgets.verdicts import TechniqueColumn

    app = make_app()
    async with app.run_test(size=(100, 30)) as pilot:
        await pilot.press("enter")
        scr = await wait_analysis(pilot)
        tabs = scr.query_one("#tabs", TabbedContent)
        await pilot.press("2", "tab", "tab")
        await pilot.pause()
        assert isinstance(app.focused, TechniqueColumn)  # focus is inside the Techniques pane
        await pilot.press("1")
        await pilot.pause()
        assert tabs.active == "summary"
        for k, name in reversed(list(enumerate(TABS))):
            await pilot.press("2", "tab", "tab", str(k + 1))
            await pilot.pause()
            assert tabs.active == name, (k + 1, app.focused)


@sync
async def test_technique_cards_share_the_width_and_never_wrap_a_matrix():
    from armrank.tui.widgets.verdicts import TechniqueColumn

    for size, per_row in (((80, 24), 2), ((200, 50), 4)):
        app = make_app()
        async with app.run_test(size=size) as pilot:
            await pilot.press("enter")
            scr = await wait_analysis(pilot)
            await pilot.press("2")
            await pilot.pause()
            cols = list(scr.query(TechniqueColumn))
            assert scr.query_one("#columns").styles.grid_size_columns == per_row
            lefts = sorted({c.region.x for c in cols if c.region.width})
            assert len(lefts) == per_row
            for c in cols:  # the whole matrix line fits in the card's content: no wrapped row
                assert c.matrix_width <= c.content_region.width or c.max_scroll_x > 0
                body = c.query_one(".col-body")
                assert body.size.width >= c.matrix_width


def test_cards_per_row():
    from armrank.tui.widgets.verdicts import cards_per_row

    assert cards_per_row(200, [15, 15, 24, 24]) == 4
    assert cards_per_row(100, [15, 15, 24, 24]) == 2  # MIN_CARD 34: two of 50
    assert cards_per_row(100, [50, 60, 0, 0]) == 1  # 64 + 64 > 100: stacked
    assert cards_per_row(20, [90]) == 1  # one card, wider than the screen: it scrolls sideways


@sync
async def test_from_the_tab_bar_end_and_page_down_scroll_the_pane_in_view():
    """Found in tmux: a new results screen has the tab bar focused (the first stop), where end and page down did
    nothing until a tab; they scroll the pane in view now, as the pane's own keys do."""
    from textual.widgets import Tabs

    app = make_app(first="scara")
    async with app.run_test(size=(80, 24)) as pilot:
        scr = await wait_analysis(pilot)
        await pilot.pause()
        pane = scr.query_one("#summary-scroll")
        assert isinstance(scr.focused, Tabs) and pane.max_scroll_y > 0
        await pilot.press("end")
        await pilot.pause()
        assert pane.scroll_y == pane.max_scroll_y
        await pilot.press("home")
        await pilot.pause()
        assert pane.scroll_y == 0
        await pilot.press("pagedown")
        await pilot.pause()
        assert pane.scroll_y > 0
        await pilot.press("5", "end")  # the Model tab's pane
        await pilot.pause()
        model = scr.query_one("#model-scroll")
        assert isinstance(scr.focused, Tabs) and model.max_scroll_y > 0 and model.scroll_y == model.max_scroll_y


@sync
async def test_a_parameter_note_takes_the_descriptions_place_at_80_columns():
    """Found in tmux: the "not applied yet" note squeezed the description to three letters a line (100x30) and was
    cut after "analyses it" at 80x24.  The note now stands in the description's place, wrapped, whole."""
    app = make_app(first="pendubot")
    async with app.run_test(size=(80, 24)) as pilot:
        scr = await wait_analysis(pilot)
        await pilot.press("6")
        k = scr.param_names.index("m1")
        inp = scr.query_one(f"#param-{k}")
        inp.focus()
        await pilot.pause()
        await pilot.press("ctrl+a", "ctrl+k", "9")
        await pilot.pause()
        err, desc = scr.query_one(f"#param-err-{k}"), inp.parent.query_one(".param-desc")
        assert "escape reverts" in str(err.render()) and not desc.display
        assert err.region.right <= 80 and err.region.width >= 40, err.region  # the description's width, wrapped
        await pilot.press("escape")  # reverts: the description is back
        await pilot.pause()
        assert desc.display and str(err.render()) == ""


@sync
async def test_a_parameter_typed_without_enter_is_applied_or_never_used(tmp_path):
    """Issue 27: results, 6, a value typed in m3 and Down: the field showed it while the analysis and the
    exported JSON used the old one.  Leaving the field applies it; while the field differs from the value
    analysed, it is marked and export refuses; escape in the field reverts it and stays on the screen."""
    import json

    from armrank.tui.screens.modals import ConfirmScreen
    from armrank.tui.screens.results import ResultsScreen

    app = make_app(export_dir=str(tmp_path))
    async with app.run_test(size=(100, 30)) as pilot:
        await pilot.press("enter")
        scr = await wait_analysis(pilot)
        await pilot.press("6")
        k = scr.param_names.index("m3")
        inp = scr.query_one(f"#param-{k}")
        inp.focus()
        await pilot.pause()
        await pilot.press("ctrl+a", "ctrl+k", "0", ".", "9")
        await pilot.pause()
        assert inp.value == "0.9"
        assert "not applied yet" in str(scr.query_one(f"#param-err-{k}").render())
        scr.action_export()  # (e types into the field; the palette's Export runs this)
        await pilot.pause()
        assert app.screen is scr and any("m3: typed but not applied" in n.message for n in app._notifications)
        await pilot.press("down")  # leaving the field applies it
        scr = await wait_analysis(pilot)
        assert {s.name: v for s, v in scr.analysis.model.params.items()}["m3"] == 0.9
        assert str(scr.query_one(f"#param-err-{k}").render()) == ""
        scr.action_export()
        await pilot.pause()
        app.screen.query_one("#path-input").value = str(tmp_path / "s.json")
        await pilot.press("enter")
        await app.workers.wait_for_complete()
        await pilot.pause()
        assert '"m3": 0.9' in (tmp_path / "s.json").read_text().replace(" ", " ")
        json.loads((tmp_path / "s.json").read_text())
        # escape in a field: the text goes back to the value in force, the screen stays
        inp.focus()
        await pilot.press("ctrl+a", "ctrl+k", "5", "escape")
        await pilot.pause()
        assert app.screen is scr and inp.value == "0.9" and not inp.has_focus
        # escape again: the edited parameter would be lost (a preset keeps none), so the screen asks
        await pilot.press("escape")
        await pilot.pause()
        assert isinstance(app.screen, ConfirmScreen)
        await pilot.press("n")
        await pilot.pause()
        assert isinstance(app.screen, ResultsScreen)


@sync
async def test_the_verdict_in_one_line_and_the_reference_column_first_at_80x24():
    """Issue 27: the verdict was only in the reference column, cut at 80 columns (``reference (exa``)."""
    from textual.widgets import DataTable

    app = make_app()
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("enter")
        scr = await wait_analysis(pilot)
        a = scr.analysis
        line = str(scr.query_one("#headline").render())
        from armrank.reports.view import summaries

        ref = next(s for s in summaries(a) if s.is_reference)
        off = [s.short for s in summaries(a) if s.agrees is False]
        assert line.startswith(f"reference (exact): {ref.verdict}")
        assert (f"disagreeing: {', '.join(off)}" in line) == bool(off)
        table = scr.query_one("#summary-table", DataTable)
        assert [str(c.label) for c in table.ordered_columns][:2] == ["", "reference (exact)"]
        # the reference column is on screen: the label column and it fit in the table's visible width
        first_two = sum(c.get_render_width(table) for c in table.ordered_columns[:2])
        assert table.region.x + first_two <= 80


@sync
async def test_the_palette_offers_every_footer_action_and_every_export_format():
    """Issue 27: the command palette had no Sweep and no "Which motors?" and its Export omitted Markdown."""
    from armrank.reports.render import REPORTERS

    app = make_app()
    async with app.run_test(size=(100, 30)) as pilot:
        await pilot.press("enter")
        scr = await wait_analysis(pilot)
        cmds = {c.title: c for c in app.get_system_commands(scr)}
        assert {"Sweep", "Which motors?", "Export the analysis", "Operating point"} <= set(cmds)
        assert all(r.suffix in cmds["Export the analysis"].help for r in REPORTERS)
        assert ".md" in cmds["Export the analysis"].help
        # found in tmux: typing "markdown" or "latex" in the palette found nothing (the entry said MD, TEX)
        assert {"Export as Markdown (.md)", "Export as LaTeX (.tex)", "Export as PDF (.pdf)"} <= set(cmds)
        cmds["Export as Markdown (.md)"].callback()
        await pilot.pause()
        assert app.screen.query_one("#path-input").value.endswith(".md")
        await pilot.press("escape")
        await pilot.pause()
        cmds["Sweep"].callback()
        await pilot.pause()
        from armrank.tui.screens.sweep import SweepScreen

        assert isinstance(app.screen, SweepScreen)


@sync
async def test_after_an_io_change_the_summary_comes_back_at_its_headline():
    """Issue 27: read down to the warnings, `i` -> apply: the new analysis was shown scrolled where the old one
    was read (and its table scrolled sideways); a new analysis is read from its verdict."""
    from textual.widgets import DataTable

    app = make_app(first="pendubot")
    async with app.run_test(size=(80, 24)) as pilot:
        scr = await wait_analysis(pilot)
        pane = scr.query_one("#summary-scroll")
        table = scr.query_one("#summary-table", DataTable)
        await pilot.press("tab")  # the summary pane
        await pilot.pause()
        assert scr.focused is pane and pane.max_scroll_y > 10
        pane.scroll_to(y=pane.max_scroll_y, animate=False)  # down to the warnings
        table.scroll_to(x=table.max_scroll_x, animate=False)
        await pilot.pause()
        assert pane.scroll_y > 10
        await pilot.press("i")
        await pilot.pause()
        await pilot.press("tab", "down", "space", "ctrl+s")  # untick the sensor q2, apply
        scr = await wait_analysis(pilot)
        assert scr.analysis.io.sensed == ["q1"]
        assert pane.scroll_y == 0 and table.scroll_x == 0
        assert scr.query_one("#headline").region.y == pane.region.y  # the verdict is the first line in sight


@sync
async def test_the_summary_lists_a_technique_that_does_not_apply_and_the_arms_own_units():
    """Issue 27: "why the techniques disagree" skipped the SCARA's linear technique without its reason, and the
    pendubot (revolute joints only) was told its distances are in "rad, rad/s, m, m/s"."""
    from textual.widgets import Static

    from armrank.tui.widgets.verdicts import TechniqueColumn

    app = make_app()
    async with app.run_test(size=(100, 30)) as pilot:
        await pilot.press("enter")  # scara
        scr = await wait_analysis(pilot)
        why = str(scr.query_one("#why", Static).render())
        assert f"• linear: not applicable: {scr.analysis.techniques['linear'].reason}" in why
        await pilot.press("escape")
        await pilot.pause()
        await pilot.press(*["down"] * 6, "enter")  # pendubot
        scr = await wait_analysis(pilot)
        assert scr.analysis.model.name == "pendubot" and set(scr.analysis.model.joint_types) == {"R"}
        warns = str(scr.query_one("#warnings", Static).render())
        assert "in the units of the state: rad, rad/s)" in warns and "m/s" not in warns
        card = str(scr.query_one("#col-reference", TechniqueColumn).query_one("#warn-reference", Static).render())
        assert "in the units of the state: rad, rad/s)" in card and "m/s" not in card
        assert "uncontrollable mode s = 0: moves dq1, dq2" in str(scr.query_one("#why", Static).render())


@sync
async def test_motors_and_sensors_chosen_back_as_opened_lose_nothing():
    """Found trying issue 27 in tmux: `i`, untick q2, apply, `i`, tick it again, apply, escape asked "The motors
    and sensors changed here will be lost" though they were the pendubot's own again; a real change still asks."""
    from armrank.tui.screens.modals import ConfirmScreen
    from armrank.tui.screens.results import ResultsScreen

    app = make_app(first="pendubot")
    async with app.run_test(size=(80, 24)) as pilot:
        scr = await wait_analysis(pilot)
        assert scr.first.sensed is None and scr.first_io == ((0,), ("q1", "q2"))
        await pilot.press("i")
        await pilot.pause()
        await pilot.press("tab", "down", "space", "ctrl+s")  # untick q2
        scr = await wait_analysis(pilot)
        assert scr.analysis.io.sensed == ["q1"] and scr.lost_choices() == "The motors and sensors"
        await pilot.press("i")
        await pilot.pause()
        await pilot.press("tab", "down", "space", "ctrl+s")  # tick it again
        scr = await wait_analysis(pilot)
        assert scr.analysis.io.sensed == ["q1", "q2"] and scr.lost_choices() == ""
        await pilot.press("escape")
        await pilot.pause()
        assert not isinstance(app.screen, (ConfirmScreen, ResultsScreen))  # left without a question


@sync
async def test_the_export_dialog_starts_where_the_last_report_went_in_its_format(tmp_path):
    """Save dialogs forgot the last path (issue 27): after a report written to another folder as Markdown, the
    next export dialog offers that folder and that format."""
    other = tmp_path / "reports"
    other.mkdir()
    app = make_app(export_dir=str(tmp_path), first="two-link")
    async with app.run_test(size=(100, 30)) as pilot:
        await wait_analysis(pilot)
        await pilot.press("e")
        await pilot.pause()
        first = app.screen.query_one("#path-input").value
        assert first == str(tmp_path / "two-link.html") or first.startswith(str(tmp_path) + os.sep), first
        await pilot.press("escape")
        await pilot.pause()
        await export_through_dialog(pilot, "e", other / "mine.md")
        assert app.last_export == str(other / "mine.md") and (other / "mine.md").is_file()
        await pilot.press("e")
        await pilot.pause()
        offered = app.screen.query_one("#path-input").value
        assert offered == str(other / "mine.md"), offered  # the same arm: its last report's name too (found in tmux)
        # a folder that does not exist: the dialog stays open with the message (it closed with "export failed")
        app.screen.query_one("#path-input").value = str(tmp_path / "nowhere" / "x.md")
        await pilot.press("enter")
        await pilot.pause()
        err = app.screen.query_one("#path-error")
        assert err.display and "does not exist" in str(err.render()), str(err.render())
        app.screen.query_one("#path-input").value = str(other / "x.docx")
        await pilot.press("enter")
        await pilot.pause()
        assert "unknown report format '.docx'" in str(app.screen.query_one("#path-error").render())
        assert not (tmp_path / "nowhere").exists()
