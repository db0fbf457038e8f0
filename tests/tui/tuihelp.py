"""Helpers for the terminal UI tests: an app factory and a wait for the analysis worker."""

import asyncio
import os

os.environ.pop("NO_COLOR", None)
os.environ.pop("TEXTUAL_THEME", None)




def make_app(**kw):
    from armrank.tui.app import ArmrankApp

    return ArmrankApp(**kw)


async def wait_analysis(pilot, timeout: float = 60.0):
    """Wait until the results screen has finished (or failed) its analysis."""
    from armrank.tui.screens.results import ResultsScreen

    loop = asyncio.get_running_loop()
    end = loop.time() + timeout
    while loop.time() < end:
        await pilot.pause(0.05)
        scr = pilot.app.screen
        if isinstance(scr, ResultsScreen) and not scr.running:
            await pilot.app.workers.wait_for_complete()
            await pilot.pause()
            return scr
    raise AssertionError(f"analysis did not finish within {timeout} s (screen {pilot.app.screen!r})")


async def export_through_dialog(pilot, key: str, path) -> None:
    """Press ``key`` (the screen's export), type ``path`` in the dialog and wait until the export is done."""
    await pilot.press(key)
    await pilot.pause()
    pilot.app.screen.query_one("#path-input").value = str(path)
    await pilot.press("enter")
    await pilot.pause()
    await pilot.app.workers.wait_for_complete()
    await pilot.pause()


CHARACTERS = {"full_stop": ".", "space": " ", "question_mark": "?"}


async def burst(pilot, *keys: str, reads: tuple[int, ...] = (), timeout: float = 30.0) -> None:
    """Keys as a terminal delivers a burst (fast typing, key repeat, a paste, a slow ssh link): queued at once,
    none handled before the next arrives (``Pilot.press`` waits between keys).  ``reads`` splits the burst
    where a loaded machine's terminal reads it in parts: after each of those key counts the event loop runs
    a few steps.  Returns once the app has handled every key."""
    from textual import events

    app = pilot.app
    for i, k in enumerate(keys):
        if i in reads:
            for _ in range(3):
                await asyncio.sleep(0)
        app.post_message(events.Key(k, k if len(k) == 1 else CHARACTERS.get(k)))
    await settle(pilot, timeout)


async def settle(pilot, timeout: float = 30.0) -> None:
    """Wait until the app has handled every key it was given (armrank.tui.key_order), then for idle."""
    loop = asyncio.get_running_loop()
    end = loop.time() + timeout
    await pilot.pause()
    while pilot.app.keys_pending:
        if loop.time() > end:
            raise AssertionError(f"keys still pending after {timeout} s")
        await pilot.pause(0.02)
    await pilot.pause()


def sync(f):
    """Run an async test with asyncio (no pytest async plugin needed)."""
    import functools

    @functools.wraps(f)
    def wrapper(*args, **kwargs):
        return asyncio.run(f(*args, **kwargs))

    return wrapper
