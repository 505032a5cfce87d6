"""Running the command line with a list of --set overrides, for the tests."""

from fts_analyze.cli import app
from typer.testing import CliRunner

runner = CliRunner()


def run_with_overrides(command: str, case: str, overrides) -> object:
    """``fts-analyze COMMAND CASE --set o1 --set o2 ...``; returns the CliRunner result."""
    args = [command, case]
    for override in overrides:
        args += ["--set", override]
    return runner.invoke(app, args)
