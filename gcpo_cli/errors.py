"""The one error type a user sees: it names the key, file or value and what was expected."""

from __future__ import annotations


class GcpoError(Exception):
    """Bad input. The CLI prints ``str(error)`` on one line and exits with code 2."""

    exit_code = 2


class ConfigError(GcpoError):
    """A config value out of its accepted range or of the wrong kind."""

    def __init__(self, key: str, value: object, expected: str) -> None:
        super().__init__(f"config key '{key}' = {value!r}: expected {expected}")
        self.key = key
        self.value = value
        self.expected = expected


def first_line(exc: BaseException) -> str:
    """A library exception's first line (pandas, pyarrow and torch write paragraphs)."""
    return (str(exc).strip().splitlines() or [type(exc).__name__])[0]


def require(condition: bool, key: str, value: object, expected: str) -> None:
    """Raise a :class:`ConfigError` unless ``condition`` holds."""
    if not condition:
        raise ConfigError(key, value, expected)


class RunFailure(GcpoError):
    """Not bad input but a failure while running (a dead worker, a full disk): one line, code 1."""

    exit_code = 1


class OutputError(RunFailure):
    """A file could not be written; the file it would have replaced is left as it was."""

    def __init__(self, path: object, exc: OSError) -> None:
        reason = exc.strerror or type(exc).__name__
        super().__init__(f"could not write {path}: {reason} (the previous file, if any, is intact)")
