"""The library's one exception family; only the CLI turns these into messages and exit codes."""


class FtsError(Exception):
    """Base of every error the library raises on purpose."""


class CaseError(FtsError, ValueError):
    """A case file, preset or override is malformed or out of range (exit code 2 in the CLI)."""


class ConfigurationError(FtsError, ValueError):
    """A robot configuration the computation cannot use: out of reach, or a singular Jacobian."""
