"""The one exception type a user sees: what went wrong, where, and what to do."""


class CosimError(Exception):
    """An error with a location (file:line, unit, variable, time) and a hint for the user."""

    def __init__(self, message, where=None, hint=None):
        super().__init__(message)
        self.message = message
        self.where = where
        self.hint = hint

    def __str__(self):
        text = f"{self.where}: {self.message}" if self.where else self.message
        if self.hint:
            text += f"\n  hint: {self.hint}"
        return text


class Interrupted(CosimError):
    """Ctrl-C ended a command; the message says where it stopped and what was kept (one line, exit 130)."""
