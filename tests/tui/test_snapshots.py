"""SVG snapshots of the results screen of both paper arms and of the editor (pytest-textual-snapshot).

Textual is pinned exactly in pyproject.toml's test extra (the tui extra allows a range; `make test-textual-range`
runs the other TUI tests on its ends, without these: tests/conftest.py marks them ``snapshot``), and NO_COLOR /
TEXTUAL_THEME are cleared (tests/conftest.py): both change the rendering.  Update with ``pytest tests/tui --snapshot-update`` after checking the SVGs.
"""

import pytest

pytest.importorskip("textual")
pytest.importorskip("pytest_textual_snapshot")

from tuihelp import make_app, wait_analysis


def _open(keys):
    async def run_before(pilot):
        await pilot.press(*keys)
        await wait_analysis(pilot)
        await pilot.pause()

    return run_before


@pytest.mark.parametrize("size", [(80, 24), (160, 50)], ids=["80x24", "160x50"])
def test_results_scara(snap_compare, size):
    assert snap_compare(make_app(show_timings=False), terminal_size=size, run_before=_open(["enter"]))


def test_results_two_link(snap_compare):
    assert snap_compare(make_app(show_timings=False), terminal_size=(80, 24), run_before=_open(["down", "enter"]))


SIZES = [(80, 24), (120, 40), (200, 50)]
SIZE_IDS = ["80x24", "120x40", "200x50"]


@pytest.mark.parametrize("size", SIZES, ids=SIZE_IDS)
def test_techniques_tab_scara(snap_compare, size):
    async def run_before(pilot):
        await _open(["enter"])(pilot)
        await pilot.press("2")
        await pilot.pause()

    assert snap_compare(make_app(show_timings=False), terminal_size=size, run_before=run_before)


def test_editor_three_links(snap_compare):
    async def run_before(pilot):
        await pilot.press("n")
        await pilot.pause()
        await pilot.press("a", "a", "t", "m")  # R-R-P, the prismatic joint without a motor
        await pilot.pause()

    assert snap_compare(make_app(show_timings=False), terminal_size=(80, 24), run_before=run_before)


@pytest.mark.parametrize("size", SIZES, ids=SIZE_IDS)
def test_editor(snap_compare, size):
    async def run_before(pilot):
        await pilot.press("n")
        await pilot.pause()

    assert snap_compare(make_app(show_timings=False), terminal_size=size, run_before=run_before)


@pytest.mark.parametrize("size", SIZES, ids=SIZE_IDS)
def test_sweep_view(snap_compare, size):
    async def run_before(pilot):
        await _open(["enter"])(pilot)
        await pilot.press("s")
        await pilot.pause()

    assert snap_compare(make_app(show_timings=False), terminal_size=size, run_before=run_before)


@pytest.mark.parametrize("size", SIZES, ids=SIZE_IDS)
def test_help(snap_compare, size):
    async def run_before(pilot):
        await pilot.press("question_mark")
        await pilot.pause()

    assert snap_compare(make_app(show_timings=False), terminal_size=size, run_before=run_before)


@pytest.mark.slow  # the pendubot's six sets are analysed for real (seconds)
@pytest.mark.parametrize("size", [(80, 24), (120, 40)], ids=["80x24", "120x40"])
def test_which_motors_pendubot(snap_compare, size):
    from test_placement_pilot import wait_placement

    async def run_before(pilot):
        await _open(["down"] * 6 + ["enter"])(pilot)
        await pilot.press("m")
        await wait_placement(pilot)
        await pilot.pause()

    assert snap_compare(make_app(show_timings=False), terminal_size=size, run_before=run_before)


@pytest.mark.parametrize("size", SIZES, ids=SIZE_IDS)
def test_parameters_tab_planar_chain(snap_compare, size):
    """The Parameters tab link by link, the first Tab on m1 (focused: tinted)."""

    async def run_before(pilot):
        await _open(["down", "down", "down", "enter"])(pilot)  # planar-chain: m, l, lc, I, b per link
        await pilot.press("6", "tab")
        await pilot.pause()

    assert snap_compare(make_app(show_timings=False), terminal_size=size, run_before=run_before)


def test_model_tab_pendubot_80x24(snap_compare):
    """Issue 27: the Model tab's heading wraps at 80 columns (it was cut), the W matrix drawn whole beside the
    scrollbar the pane's keys move, the keys named under the heading."""

    async def run_before(pilot):
        await _open(["down"] * 6 + ["enter"])(pilot)
        await pilot.press("5")
        await pilot.pause()

    assert snap_compare(make_app(show_timings=False), terminal_size=(80, 24), run_before=run_before)


def test_summary_pendubot_off_equilibrium_80x24(snap_compare):
    """The pendubot at q = pi/2, 0 at 80 columns: the headline, the reference column first and whole, the
    technique columns beyond the screen scrolled to by ctrl+pagedown in the summary pane (the row names and
    the reference column stay)."""

    async def run_before(pilot):
        await _open(["down"] * 6 + ["enter"])(pilot)
        scr = pilot.app.screen
        scr.request = scr.request.with_choice(at="q=pi/2,0")  # as the operating-point dialog applies it
        scr.start()
        await wait_analysis(pilot)
        await pilot.press("tab", "ctrl+pagedown")
        await pilot.pause()

    assert snap_compare(make_app(show_timings=False), terminal_size=(80, 24), run_before=run_before)
