"""The analysed arm drawn beside its summary: at the operating point, with its motors and sensors, and the first
lost mode (the reference's, when it has one) as a dotted ghost displaced along the mode's motion."""

from __future__ import annotations

from textual import work
from textual.app import ComposeResult
from textual.containers import Vertical
from textual.markup import escape
from textual.widgets import Static

from armrank.reports.armdraw import Marks
from armrank.tui.widgets.armcanvas import ArmCanvas

WIDE = 130  # columns from which the drawing sits beside the summary table (below it otherwise)


def mode_caption(a) -> tuple[list, str]:
    """The ghost poses and the caption line of an analysis (the first lost mode, named with its techniques)."""
    from armrank.reports.armfigures import lost_modes

    found, velocity_only = lost_modes(a)
    if not found:
        return [], "velocities only: " + velocity_only[0] if velocity_only else "no lost mode to show"
    f = found[0]
    more = f" (+{len(found) - 1} more in the report)" if len(found) > 1 else ""
    return [a.point.q + f.dq], f"dotted: {f.mode}, {', '.join(f.by)}{more}"


class ArmPane(Vertical):
    DEFAULT_CSS = """
    ArmPane { height: 1fr; border: round $primary-darken-2; }
    ArmPane.beside { width: 40%; min-width: 30; }
    ArmPane.below { height: 11; width: 1fr; }
    ArmPane #arm-caption { height: auto; color: $text-muted; padding: 0 1; }
    """

    def compose(self) -> ComposeResult:
        yield ArmCanvas()
        yield Static("", id="arm-caption", markup=False)

    def show_analysis(self, a) -> None:
        self.border_title = escape(f"{a.model.name} at {a.point.label}")  # a border title is markup; a name is text
        canvas = self.query_one(ArmCanvas)
        if a.model.pose(a.point.q) is None:
            canvas.show_message(f"{a.model.name} has no kinematics to draw")
            self.query_one("#arm-caption", Static).update("")
            return
        ghosts, caption = mode_caption(a)
        canvas.show_arm(a.model, a.point.q, Marks(frozenset(a.io.actuated), tuple(a.io.sensed)), ghosts)
        self.query_one("#arm-caption", Static).update(caption)


def spec_model(spec):
    """The model an editor's spec is drawn from: the numeric chain where it represents the spec exactly (no
    derivation to wait for), the symbolic derivation otherwise (the engine's geometry cache keeps it)."""
    from armrank.core.arms.engine import model_for_spec, numeric_supported

    return model_for_spec(spec, "numeric" if numeric_supported(spec) is None else "symbolic")


class SpecArmPane(Vertical):
    """The editor's live drawing: the arm being edited at q = 0, redrawn after every edit (in a thread)."""

    DEFAULT_CSS = """
    SpecArmPane { border: round $primary-darken-2; }
    SpecArmPane.beside { width: 36; height: 12; }
    SpecArmPane.below { width: 1fr; height: 10; }
    SpecArmPane #spec-caption { height: 1; color: $text-muted; padding: 0 1; }
    """

    generation = 0

    def compose(self) -> ComposeResult:
        yield ArmCanvas()
        yield Static("", id="spec-caption", markup=False)

    def on_mount(self) -> None:
        self.border_title = "the arm at q = 0"

    def show_spec(self, spec_dict: dict) -> None:
        """Redraw for ``spec_dict`` (the editor's, validated here; a spec with errors says so and keeps no drawing)."""
        import copy

        self.generation += 1
        self._build(self.generation, copy.deepcopy(spec_dict))

    @work(thread=True, exclusive=True, group="spec-drawing")
    def _build(self, gen: int, spec_dict: dict) -> None:
        from armrank.core.arms.spec import spec_from_dict
        from armrank.core.errors import InputError

        try:
            spec = spec_from_dict(spec_dict)
            model = spec_model(spec)
            got: tuple = (model, [i for i, lk in enumerate(spec.links) if lk.actuated], list(spec.sensed or []), "")
        except InputError as e:
            got = (None, [], [], f"not drawn until fixed: {e}")
        except Exception as e:  # noqa: BLE001 - the pane says why it cannot draw
            got = (None, [], [], f"not drawn: {type(e).__name__}: {e}")
        self.app.call_from_thread(self._built, gen, got)

    def _built(self, gen: int, got: tuple) -> None:
        if gen != self.generation:
            return  # a later edit's drawing is on its way
        model, act, sensed, err = got
        canvas = self.query_one(ArmCanvas)
        if model is None:
            canvas.show_message(err)
            self.query_one("#spec-caption", Static).update("")
            return
        canvas.show_arm(model, [0.0] * model.n, Marks(frozenset(act), tuple(sensed)))
        self.query_one("#spec-caption", Static).update(f"{'-'.join(model.joint_types)} · motors {', '.join(str(j + 1) for j in act) or 'none'}")
