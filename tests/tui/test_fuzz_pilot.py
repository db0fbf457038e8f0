"""TUI fuzz: seeded random keys, clicks and text inputs across every screen.

The run is split in phases; each phase first reaches one screen the way a user would (preset
list, results of a preset, the editor, the help, the operating point, inputs/outputs, a path
prompt, the command palette, the number-of-links prompt), then sends random events there and
wherever they lead.  After every event the app must still run, with no unhandled exception
(``app._exception``) and no error notification or inline message that is an exception leaking
through (``Traceback``, or ``TypeError: ...`` and the like, which the screens' last-resort handlers
would show).  The log of the last events is printed on failure; the same seed replays the same
events (worker timing aside).

Two things are switched off, as a user cannot trigger them by accident: *quit* (ctrl+q, the footer's
Quit and the palette's Quit command would end the run: the quit path has its own test) and the
WeasyPrint rendering of an exported PDF, replaced by a stub so an export costs milliseconds.
"""

from __future__ import annotations

import asyncio
import random
import re
from pathlib import Path

import pytest

pytest.importorskip("textual")

from tuihelp import sync

SIZE = (100, 32)
KEYS = (["up", "down", "left", "right", "enter", "escape", "tab", "shift+tab", "space", "backspace", "delete", "home",
         "end", "pageup", "pagedown", "a", "x", "t", "m", "n", "o", "i", "e", "r", "q", "plus", "minus", "question_mark",
         "left_square_bracket", "right_square_bracket", "ctrl+s", "ctrl+o", "ctrl+r", "f5", "f1", "ctrl+up", "ctrl+down",
         "ctrl+a", "ctrl+k", "ctrl+p"] + [str(d) for d in range(10)])
TEXTS = ["0", "1", "2", "3", "-1", "0.5", "1e-9", "1e309", "nan", "inf", "-inf", "abc", "", " ", "pi/2", "pi/0", "q=1,2",
         "q=pi/2,0,0", "q=0", "q=", "q=1e999,0", "equilibrium:0", "equilibrium:99", "31", "99", "0x10", "1_000", "x.toml",
         "out.json", "out.md", "out.tex", "out.html", "out.pdf", "out.docx", "/nonexistent/dir/f.json", "..", ".", "1,2",
         "ümlaut", "[", "'", "\"", "-0", "1e-300", "12345678901234567890", "Analyse hao", "Analyse pendubot", "Help",
         "Operating point", "Export", "Build an arm", "Actuated",
         # files made by run_fuzz in the working directory, for the editor's load prompt (ctrl+o)
         "scara_dh.toml", "planar_rrp.toml", "blob.toml", "broken.toml", "bad.toml", "adir", "missing.toml"]
LEAK = re.compile(r"Traceback|^\w*(Error|Exception|NoMatches|Warning)\b: |\b(TypeError|AttributeError|KeyError|IndexError|"
                  r"NameError|UnboundLocalError|ZeroDivisionError|RecursionError|NoMatches|ScreenStackError|"
                  r"AssertionError|LinAlgError)\b")
INLINE = ("#op-error", "#op-eq-status", "#editor-status", "#err-link", "#err-arm", "#context", "#status")


def fuzz_app(tmp_path):
    from textual.app import SystemCommand

    import armrank.tui.app as app_module
    from armrank.tui.app import ArmrankApp

    class FuzzApp(ArmrankApp):
        CSS_PATH = str(Path(app_module.__file__).with_name("app.tcss"))  # relative paths resolve against this file
        quit_requests = 0
        messages: list = []

        async def action_quit(self) -> None:  # the fuzz keeps going; quitting has its own test
            self.quit_requests += 1

        def get_system_commands(self, screen):
            for c in super().get_system_commands(screen):
                if isinstance(c, SystemCommand) and c.title.lower().startswith("quit"):
                    continue
                yield c

        def notify(self, message, *, title="", severity="information", timeout=None, markup=True):
            self.messages.append((str(severity), str(title), str(message)))
            return super().notify(message, title=title, severity=severity, timeout=timeout, markup=markup)

    app = FuzzApp(export_dir=str(tmp_path), show_timings=False)
    app.messages = []
    return app


class Fuzzer:
    def __init__(self, pilot, seed: int):
        self.pilot = pilot
        self.app = pilot.app
        self.rng = random.Random(seed)
        self.log: list[str] = []
        self.screens: set[str] = set()
        self.seen_messages = 0
        self.steps = 0

    # ---- checks ------------------------------------------------------------------------------
    def fail(self, why: str):
        tail = "\n".join(self.log[-40:])
        raise AssertionError(f"{why}\nlast events:\n{tail}")

    def check(self, inline: bool = True) -> None:
        app = self.app
        if app._exception is not None:
            self.fail(f"unhandled exception: {type(app._exception).__name__}: {app._exception}")
        if not app.is_running or app.return_code not in (None, 0):
            self.fail(f"the app stopped (return code {app.return_code})")
        for sev, title, msg in app.messages[self.seen_messages:]:
            if sev == "error" and LEAK.search(msg):
                self.fail(f"an exception reached the screen as a notification: [{title}] {msg}")
        self.seen_messages = len(app.messages)
        scr = app.screen
        self.screens.add(type(scr).__name__)
        for wid in INLINE if inline else ():
            for w in scr.query(wid):
                text = str(w.render())
                if LEAK.search(text):
                    self.fail(f"an exception reached the screen in {wid}: {text}")

    # ---- events ------------------------------------------------------------------------------
    async def step(self) -> None:
        r = self.rng.random()
        p = self.pilot
        if r < 0.62:
            key = self.rng.choice(KEYS)
            self.log.append(f"key {key} on {type(self.app.screen).__name__}")
            await p.press(key)
        elif r < 0.82:
            text = self.rng.choice(TEXTS)
            focused = self.app.focused
            from textual.widgets import Input

            if isinstance(focused, Input) and self.rng.random() < 0.5:
                self.log.append(f"set {focused.id}={text!r} (+enter)")
                focused.value = text
                await p.pause()
                await p.press("enter")
            else:
                self.log.append(f"type {text!r} on {type(self.app.screen).__name__}")
                await p.press(*[c for c in text])
        else:
            x, y = self.rng.randrange(SIZE[0]), self.rng.randrange(SIZE[1])
            self.log.append(f"click ({x}, {y}) on {type(self.app.screen).__name__}")
            await p.click(offset=(x, y))
        self.steps += 1
        self.check(inline=self.steps % 5 == 0)

    # ---- reaching a screen -------------------------------------------------------------------
    async def home(self) -> None:
        from armrank.tui.screens.presets import PresetScreen

        for _ in range(30):
            if isinstance(self.app.screen, PresetScreen) and len(self.app.screen_stack) == 2:
                return
            from armrank.tui.screens.modals import ConfirmScreen

            # leaving the editor with unsaved changes asks first; escape answers "stay", y "leave"
            key = "y" if isinstance(self.app.screen, ConfirmScreen) else "escape"
            self.log.append(f"home: {key} on {type(self.app.screen).__name__}")
            await self.pilot.press(key)
            await self.pilot.pause(0.05)
            self.check()
        self.fail(f"escape does not lead back to the preset list (stack {[type(s).__name__ for s in self.app.screen_stack]})")

    async def wait_idle(self, timeout: float = 60.0) -> None:
        """Wait until no analysis is running on the results screen (bounded)."""
        from armrank.tui.screens.results import ResultsScreen

        loop = asyncio.get_running_loop()
        end = loop.time() + timeout
        while loop.time() < end:
            scr = self.app.screen
            if not (isinstance(scr, ResultsScreen) and scr.running):
                return
            await self.pilot.pause(0.05)
        self.fail("an analysis did not finish within the timeout")

    async def reach(self, where: str) -> None:
        await self.home()
        self.log.append(f"--- phase {where}")
        p = self.pilot
        if where == "presets":
            return
        if where.startswith("results:") or where in ("oppoint", "io", "export", "links", "help"):
            name = where.split(":", 1)[1] if ":" in where else ("hao" if where == "links" else "two-link")
            self.app.open_preset(name)
            await p.pause()
            await self.wait_idle()
            key = {"oppoint": "o", "io": "i", "export": "e", "links": "n", "help": "question_mark"}.get(where)
            if key:
                await p.press(key)
                await p.pause(0.1)
        elif where == "editor":
            await p.press("n")
        elif where == "palette":
            await p.press("ctrl+p")
            await p.pause(0.2)
        await p.pause()
        self.check()


PHASES = ["presets", "results:scara", "editor", "oppoint", "io", "export", "help", "results:two-link", "palette",
          "links", "editor", "results:pendubot", "oppoint", "editor", "results:lee-3link", "io"]


async def run_fuzz(tmp_path, monkeypatch, events: int, seed: int) -> Fuzzer:
    monkeypatch.chdir(tmp_path)  # the editor saves and loads relative paths
    import armrank.reports.pdf as pdf

    monkeypatch.setattr(pdf, "html_to_pdf", lambda html, cancel=None: b"%PDF-1.4\n% armrank fuzz stub\n")  # render_report passes the cancellation
    import shutil

    from conftest import REPO

    for name in ("scara_dh.toml", "planar_rrp.toml"):
        shutil.copy(Path(REPO) / "core" / "examples" / name, tmp_path / name)
    (tmp_path / "blob.toml").write_bytes(bytes(random.Random(seed).randrange(256) for _ in range(300)))
    (tmp_path / "broken.toml").write_text('kind = "planar"\n[[links]\njoint = R\n')
    (tmp_path / "bad.toml").write_text('kind = "planar"\n[[links]]\njoint = "R"\nmass = -1\nlength = 0.5\n')
    (tmp_path / "adir").mkdir()
    app = fuzz_app(tmp_path)
    async with app.run_test(size=SIZE) as pilot:
        fz = Fuzzer(pilot, seed)
        fz.check()
        per = max(1, events // len(PHASES))
        done = 0
        k = 0
        while done < events:
            await fz.reach(PHASES[k % len(PHASES)])
            for _ in range(min(per, events - done)):
                await fz.step()
                done += 1
            k += 1
        await fz.wait_idle()
        await fz.home()
        await app.workers.wait_for_complete()
        await pilot.pause()
        fz.check()
        assert app.is_running
    assert app._exception is None
    return fz


EVERY_SCREEN = {"PresetScreen", "ResultsScreen", "EditorScreen", "HelpScreen", "OperatingPointScreen", "IOScreen",
                "PathPrompt", "CommandPalette"}


@pytest.mark.slow  # 40 s; the slow set also has the 2,000-event fuzz
@sync
async def test_fuzz_160_events(tmp_path, monkeypatch):
    """The short run of the normal suite (about 0.2 s an event here: 300 events took 67 s)."""
    fz = await run_fuzz(tmp_path, monkeypatch, 160, seed=8)
    assert fz.screens >= EVERY_SCREEN, EVERY_SCREEN - fz.screens


@pytest.mark.slow
@sync
async def test_fuzz_2000_events(tmp_path, monkeypatch):
    fz = await run_fuzz(tmp_path, monkeypatch, 2000, seed=2026)
    assert fz.screens >= EVERY_SCREEN, EVERY_SCREEN - fz.screens
