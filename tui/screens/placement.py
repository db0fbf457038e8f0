"""The "Which motors?" view: every motor set and sensor set of the arm on the results screen, the minimal ones first.

It runs :func:`armrank.core.analysis.placement.placement_of` (what ``armrank placement`` runs) on the
results screen's request and built model, in a thread worker with a progress bar (one step per set) that
posts :class:`PlacementScreen.SearchFinished` or :class:`PlacementScreen.SearchFailed`;
*escape* stops it between two sets and goes back.  ``a`` switches between the results screen's operating
point and every isolated equilibrium, ``c`` cycles the sensor candidates (positions, velocities, the end
effector, all).
"""

from __future__ import annotations

from dataclasses import replace

from rich.text import Text
from textual import work
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, VerticalScroll
from textual.message import Message
from textual.screen import Screen
from textual.widgets import DataTable, Footer, Header, Label, ProgressBar, Static
from textual.worker import get_current_worker

from armrank.core.analysis.pipeline import Arm, Cancelled, Request
from armrank.core.analysis.placement import SENSOR_POOLS, Placement
from armrank.reports.placement import placement_view, search_cells
from armrank.tui.fields import describe

HEADERS = {"linearization": "lineariz.", "modified_linear": "mod. linear"}  # narrower, so the table fits 80 columns
POOL_WORDS = {"q": "joint positions", "dq": "joint velocities", "ee": "the end effector", "all": "positions, velocities, end effector"}
STYLE = {"yes": "green", "no": "bold red", "not shown": "yellow"}


def header(tid: str) -> str:
    from armrank.reports.terminal import short

    return HEADERS.get(tid, short(tid))


def point_cell(p: str) -> str:
    """``equilibrium:3`` as ``eq 3`` (the column stays narrow at 80 columns)."""
    return "eq " + p.split(":", 1)[1] if p.startswith("equilibrium:") else p


class PlacementScreen(Screen):
    class SearchFinished(Message):
        """The search of run ``generation`` is done (posted by the worker thread)."""

        def __init__(self, generation: int, placement: Placement) -> None:
            super().__init__()
            self.generation, self.placement = generation, placement

    class SearchFailed(Message):
        def __init__(self, generation: int, error: Exception) -> None:
            super().__init__()
            self.generation, self.error = generation, error

    BINDINGS = [
        Binding("escape", "back", "Back"),
        Binding("a", "toggle_points", "At: point/equilibria"),
        Binding("c", "cycle_sensors", "Sensors"),
        Binding("question_mark,f1", "app.help", "Help"),
    ]

    def __init__(self, request: Request, arm: Arm, at: str, actuated: list[int], **kw):
        super().__init__(**kw)
        self.request, self.arm, self.point, self.actuated = request, arm, at, list(actuated)
        self.at = at  # the point(s) of the search: the results screen's point, or "equilibria"
        self.sensors = "q"
        self.result: Placement | None = None
        self.running = False
        self.generation = 0

    def compose(self) -> ComposeResult:
        yield Header(icon="◆")
        yield Static("", id="placement-intro")
        with Horizontal(id="placement-progress-row"):
            yield ProgressBar(total=1, show_eta=False, show_percentage=False, id="placement-progress")
            yield Label("", id="placement-status", markup=False)
        with VerticalScroll(id="placement-body"):
            yield Static("", id="placement-answer")
            yield Static("", id="placement-motors-title", classes="placement-title")
            yield DataTable(id="placement-motors", cursor_type="none", zebra_stripes=True)
            yield Static("", id="placement-motors-note", classes="placement-note")
            yield Static("", id="placement-sensors-title", classes="placement-title")
            yield DataTable(id="placement-sensors", cursor_type="none", zebra_stripes=True)
            yield Static("", id="placement-sensors-note", classes="placement-note")
        yield Footer()

    def on_mount(self) -> None:
        self.title = "armrank"
        self.sub_title = f"which motors? {self.arm.model.name}"
        self.start()

    # ---- running ------------------------------------------------------------------------------
    def _intro(self) -> Text:
        m = self.arm.model
        act = ", ".join(str(j + 1) for j in self.actuated) or "none"
        where = "every isolated equilibrium" if self.at == "equilibria" else self.at
        return Text.assemble(("Which motors? ", "bold"), f"{m.name}: every motor set and every sensor set at {where}; "
                             f"sensors from {POOL_WORDS[self.sensors]}, with motors on joint(s) {act}")

    def start(self) -> None:
        self.generation += 1
        self.running = True
        self.query_one("#placement-intro", Static).update(self._intro())
        self.query_one("#placement-progress-row").display = True
        self.query_one("#placement-progress", ProgressBar).update(total=None, progress=0)
        self.query_one("#placement-status", Label).update("starting…  (escape stops)")
        self._work(self.generation, self.at, self.sensors)

    @work(thread=True, exclusive=True, group="placement")
    def _work(self, gen: int, at: str, sensors: str) -> None:
        from armrank.core.analysis.placement import placement_of

        worker = get_current_worker()

        def stopped() -> bool:
            return worker.is_cancelled or gen != self.generation

        def progress(done: int, total: int, text: str) -> None:
            if not stopped():
                self.app.call_from_thread(self._progress, gen, done, total, text)

        try:
            every = at == "equilibria"
            request = replace(self.request.with_choice(at=None if every else at), actuated=tuple(self.actuated))
            p = placement_of(request, sensors, every_equilibrium=every, arm=self.arm, progress=progress, cancelled=stopped)
        except Cancelled:
            return
        except Exception as e:  # noqa: BLE001 - every error becomes a message on the screen
            self.post_message(self.SearchFailed(gen, e))
            return
        self.post_message(self.SearchFinished(gen, p))

    def _progress(self, gen: int, done: int, total: int, text: str) -> None:
        if gen == self.generation and self.running:
            self.query_one("#placement-progress", ProgressBar).update(total=total, progress=done)
            self.query_one("#placement-status", Label).update(f"{done}/{total} sets: {text}  (escape stops)")

    def on_placement_screen_search_failed(self, message: PlacementScreen.SearchFailed) -> None:
        from armrank.core.errors import InputError

        e = message.error
        if message.generation != self.generation:
            return
        self.running = False
        self.query_one("#placement-progress-row").display = False
        msg = describe(e) if isinstance(e, InputError) else f"{type(e).__name__}: {e}"
        self.query_one("#placement-answer", Static).update(Text("placement failed: " + msg, style="bold red"))

    def on_placement_screen_search_finished(self, message: PlacementScreen.SearchFinished) -> None:
        if message.generation != self.generation:
            return  # stopped: its result is discarded
        self.running = False
        self.result = message.placement
        self.query_one("#placement-progress-row").display = False
        self.show()

    # ---- showing ------------------------------------------------------------------------------
    def show(self) -> None:
        p = self.result
        if p is None:
            return
        v = placement_view(p)
        t = Text()
        for line in v.answer:
            t.append("• " + line + "\n", style="bold")
        t.append(v.legend, style="dim")
        self.query_one("#placement-answer", Static).update(t)
        for key, search, sv in (("motors", p.motors, v.searches[0]), ("sensors", p.sensors, v.searches[1])):
            headers, rows = search_cells(search, header)
            one_point = len(p.points) == 1
            table = self.query_one(f"#placement-{key}", DataTable)
            table.clear(columns=True)
            for k, h in enumerate(headers):
                if not (one_point and k == 1):
                    table.add_column(h, key=f"c{k}")
            for row in rows:
                cells = [Text(point_cell(c) if k == 1 else c, style=STYLE.get(c.rstrip("*"), "")) for k, c in enumerate(row)]
                table.add_row(*[c for k, c in enumerate(cells) if not (one_point and k == 1)])
            self.query_one(f"#placement-{key}-title", Static).update(Text(sv.title + (f" at {p.points[0]}" if one_point else ""), style="bold"))
            self.query_one(f"#placement-{key}-note", Static).update(Text(sv.note, style="dim"))

    # ---- keys ---------------------------------------------------------------------------------
    def action_toggle_points(self) -> None:
        self.at = self.point if self.at == "equilibria" else "equilibria"
        self.start()

    def action_cycle_sensors(self) -> None:
        self.sensors = SENSOR_POOLS[(SENSOR_POOLS.index(self.sensors) + 1) % len(SENSOR_POOLS)]
        self.start()

    def action_back(self) -> None:
        if self.running:
            self.generation += 1  # the worker stops before its next set; its result is discarded
            self.running = False
            self.workers.cancel_group(self, "placement")
        self.app.pop_screen()
