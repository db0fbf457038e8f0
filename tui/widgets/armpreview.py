"""The preview pane of the arm list: the highlighted preset drawn at its origin, with one line of facts.

The model is built in a thread (the numeric chain where it represents the preset exactly, so no derivation waits;
the paper's printed models and absolute-angle chains symbolically) and kept, so moving back and forth is instant.
"""

from __future__ import annotations

from textual import work
from textual.app import ComposeResult
from textual.containers import Vertical
from textual.widgets import Static

from armrank.reports.armdraw import Marks
from armrank.tui.widgets.armcanvas import ArmCanvas


def preview_model(name: str):
    """The model a preset is drawn from, and its motors (0-based) by default."""
    from armrank.core.arms.engine import model_for_spec, numeric_supported
    from armrank.core.arms.presets import build_preset, get_preset

    p = get_preset(name)
    if p.spec is not None:
        spec = p.spec(p.default_n) if p.takes_n else p.spec()
        model = model_for_spec(spec, "numeric" if numeric_supported(spec) is None else "symbolic")
        act = [i for i, lk in enumerate(spec.links) if lk.actuated]
    else:
        model = build_preset(name)
        act = list(range(model.n))
    if p.default_actuated is not None:
        act = [j - 1 for j in p.default_actuated]
    return model, act


def facts(model, act: list[int]) -> str:
    pose = model.pose([0.0] * model.n)
    shape = "planar" if pose is not None and pose.plane() is not None else "spatial"
    motors = ", ".join(str(j + 1) for j in act) or "none"
    return f"{'-'.join(model.joint_types)} · {shape} · {model.kind} · motors {motors}"


class ArmPreview(Vertical):
    DEFAULT_CSS = """
    ArmPreview { width: 40%; min-width: 26; height: 1fr; border: round $primary-darken-2; padding: 0 0; }
    ArmPreview #preview-facts { height: auto; color: $text-muted; padding: 0 1; }
    """

    def __init__(self, **kw) -> None:
        super().__init__(**kw)
        self._models: dict[str, tuple] = {}
        self.wanted: str | None = None

    def compose(self) -> ComposeResult:
        yield ArmCanvas(id="preview-canvas")
        yield Static("", id="preview-facts", markup=False)

    def preview(self, name: str | None) -> None:
        self.wanted = name
        canvas = self.query_one(ArmCanvas)
        if not name or name.startswith("__"):
            canvas.show_message("a new arm: build it link by link in the editor")
            self.query_one("#preview-facts", Static).update("")
            self.border_title = "new arm"
            return
        self.border_title = name
        if name in self._models:
            self._show(name)
        else:
            canvas.show_message("drawing…")
            self._build(name)

    @work(thread=True, exclusive=True, group="preview")
    def _build(self, name: str) -> None:
        try:
            model, act = preview_model(name)
            got: tuple = (model, act, facts(model, act))
        except Exception as e:  # noqa: BLE001 - the pane says why it cannot draw
            got = (None, [], f"cannot draw {name}: {e}")
        self.app.call_from_thread(self._built, name, got)

    def _built(self, name: str, got: tuple) -> None:
        self._models[name] = got
        if name == self.wanted:
            self._show(name)

    def _show(self, name: str) -> None:
        model, act, text = self._models[name]
        canvas = self.query_one(ArmCanvas)
        if model is None:
            canvas.show_message(text)
            text = ""
        else:
            canvas.show_arm(model, [0.0] * model.n, Marks(frozenset(act)))
        self.query_one("#preview-facts", Static).update(text)
