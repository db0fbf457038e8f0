"""Errors the core raises; the command line maps them to exit codes (2 bad input, 3 computation)."""


class ArmrankError(Exception):
    """Base class."""


ALLOWED_MAX_ITEMS = 12
"""Items of a comma-separated "allowed" list shown in a message (the links of a 10,000-link URDF are not)."""
ALLOWED_MAX_CHARS = 400
"""Characters of an "allowed" list shown in a message."""


def shorten_list(allowed: str, items: int = ALLOWED_MAX_ITEMS, chars: int = ALLOWED_MAX_CHARS) -> str:
    """A comma-separated ``allowed`` list cut to its first ``items`` (and at most ``chars`` characters), with the
    count of those left out: ``l0, l1, ..., l11, ... and 9988 more``.  A short list is returned as it is."""
    parts = allowed.split(", ")
    if len(parts) <= items and len(allowed) <= chars:
        return allowed
    shown: list[str] = []
    for p in parts[:items]:
        if len(", ".join([*shown, p])) > chars:
            break
        shown.append(p)
    if not shown:
        return allowed[:chars] + f"... ({len(allowed) - chars} more characters)"
    return ", ".join(shown) + f", ... and {len(parts) - len(shown)} more"


class InputError(ArmrankError, ValueError):
    """Bad user input. ``field`` names the offending field path; ``allowed`` what would be accepted."""

    def __init__(self, field: str, message: str, allowed: str | None = None):
        self.field = field
        self.message = message
        self.allowed = allowed
        text = f"{field}: {message}"
        if allowed:
            text += f" (allowed: {shorten_list(allowed)})"
        super().__init__(text)

    def renamed(self, field: str) -> "InputError":
        """The same error about ``field`` (a caller that knows the field's full name)."""
        return InputError(field, self.message, self.allowed)


class ComputationError(ArmrankError, RuntimeError):
    """A computation that could not be carried out (singular inertia matrix, ...)."""


class Cancelled(Exception):
    """The caller asked to stop (an analysis between two stages, a report before it is written)."""
