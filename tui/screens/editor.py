"""The arm editor (placeholder)."""
from textual.screen import Screen
from textual.widgets import Static, Footer

class EditorScreen(Screen):
    BINDINGS = [("escape", "app.pop_screen", "Back")]
    def __init__(self, spec=None, **kw):
        super().__init__(**kw)
    def compose(self):
        yield Static("editor")
        yield Footer()
