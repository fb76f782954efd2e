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


def require(condition: bool, key: str, value: object, expected: str) -> None:
    """Raise a :class:`ConfigError` unless ``condition`` holds."""
    if not condition:
        raise ConfigError(key, value, expected)
