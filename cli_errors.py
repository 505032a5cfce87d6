"""One rule for every failure of the command line: exit 2 and one ``error:`` line.

The command group (``GuardedGroup``) runs every command and turns into one line:
- the library's errors (FtsError: a bad case, ``--set``, grid, URDF or output path);
- Typer's and Click's usage errors (unknown command or option, a missing ``--grid``), which
  Typer would draw as a multi-line box;
- anything unexpected (a bug, or an input the checks missed), named by its type.
With ``--json`` on the command line, an exit-2 failure also prints ``{"error": ..., "key":
...}`` on stdout. ``--debug`` (anywhere on the line) prints the traceback as well.
"""

from __future__ import annotations

import json
import sys
import traceback

import typer
from typer.core import TyperGroup

try:  # Typer >= 0.20 carries its own copy of Click
    from typer._click import exceptions as usage
except ImportError:  # pragma: no cover - older Typer on Click
    from click import exceptions as usage

from fts_analysis import FtsError, error_key

MESSAGE_LIMIT = 600  # characters of one error line (a hostile value is cut, not echoed whole)


def one_line(message: str) -> str:
    """``message`` on one line, cut to MESSAGE_LIMIT characters."""
    text = " ".join(str(message).split())
    if len(text) > MESSAGE_LIMIT:
        text = text[:MESSAGE_LIMIT - 25] + f"... ({len(text)} characters)"
    return text


def given_value(args: list[str], option: str) -> str | None:
    """The value the command line gave ``option`` (its last occurrence), or None."""
    found = None
    for i, arg in enumerate(args):
        if arg == option and i + 1 < len(args):
            found = args[i + 1]
        elif arg.startswith(option + "="):
            found = arg[len(option) + 1:]
    return found


def usage_message(err: usage.ClickException,
                  args: list[str] | None = None) -> tuple[str, str | None]:
    """(message, key) of a Click usage error, naming what is allowed and the value given
    (``args``: the command line)."""
    ctx = getattr(err, "ctx", None)
    message = err.format_message().rstrip(".")
    key = None
    if isinstance(err, usage.NoSuchOption):
        key = err.option_name
        if ctx is not None:
            names = sorted(o for p in ctx.command.params for o in p.opts if o.startswith("-"))
            message += f"; options of '{ctx.command_path}': {', '.join(names + ['--help'])}"
    elif isinstance(err, usage.MissingParameter) and err.param is not None:
        key = (err.param.opts or [err.param.name])[0]
        if getattr(err.param, "help", None):
            message += f"; expected {key}: {err.param.help}"
    elif isinstance(err, usage.BadParameter) and err.param is not None:
        key = (err.param.opts or [err.param.name])[0]
        value = given_value(args or [], key)
        if value is not None:
            shown = repr(value) if len(value) <= 60 else repr(value[:40]) + "..."
            message = f"{key} = {shown}: {message}"
    elif ctx is not None and hasattr(ctx.command, "list_commands") and "command" in message:
        commands = ", ".join(sorted(ctx.command.list_commands(ctx)))
        message += f"; commands: {commands}"
    if ctx is not None:
        message += f" (see '{ctx.command_path} --help')"
    return message, key


NUMERICAL = ("LinAlgError", "FloatingPointError", "OverflowError", "ZeroDivisionError")


def unexpected_message(err: Exception) -> str:
    """The line for an exception nobody raised on purpose; numerical breakdowns say so."""
    name = type(err).__name__
    if name in NUMERICAL:
        return (f"the case's closed loop cannot be computed: a matrix is singular or not finite "
                f"({name}: {err}); expected gains, masses and lengths of magnitudes that work "
                "together (see README, Limits)")
    return (f"unexpected {name}: {err or 'no message'} (a bug, or an input the checks missed; "
            "--debug shows the traceback)")


def report(message: str, key: str | None, code: int, as_json: bool) -> int:
    """Print the one ``error:`` line (and, for ``--json``, the error object); return ``code``."""
    line = one_line(message)
    if as_json and code == 2:
        try:
            sys.stdout.write(json.dumps({"error": line, "key": key}) + "\n")
            sys.stdout.flush()
        except OSError:
            pass  # stdout itself is broken; the stderr line still says why
    sys.stderr.write(f"error: {line}\n")
    sys.stderr.flush()
    return code


def _flags(args: list[str]) -> tuple[list[str], bool, bool]:
    """(args without --debug, debug, json) from the options before a ``--``."""
    cut = args.index("--") if "--" in args else len(args)
    head, tail = args[:cut], args[cut:]
    debug = "--debug" in head
    return [a for a in head if a != "--debug"] + tail, debug, "--json" in head


def run_guarded(group_main, args, standalone_mode: bool, **extra) -> int:
    """Run the group's Click ``main`` without its standalone handling; return the exit code."""
    args, debug, as_json = _flags(list(sys.argv[1:] if args is None else args))
    try:
        code = group_main(args=args, standalone_mode=False, **extra)
        code = code if isinstance(code, int) else 0
        sys.stdout.flush()
    except usage.NoArgsIsHelpError as err:
        err.show()
        code = 2
    except usage.ClickException as err:
        message, key = usage_message(err, args)
        code = report(message, key, 2, as_json)
    except typer.Abort:
        code = report("aborted", None, 1, False)
    except FtsError as err:
        if debug:
            traceback.print_exc()
        code = report(str(err), error_key(err), getattr(err, "code", 2), as_json)
    except OSError as err:
        if debug:
            traceback.print_exc()
        where = f" '{err.filename}'" if err.filename else " (stdout or stderr)"
        code = report(f"input/output error on{where}: {err.strerror or err}", err.filename, 2,
                      as_json)
    except Exception as err:  # noqa: BLE001  (the one place unexpected errors become a line)
        if debug:
            traceback.print_exc()
        code = report(unexpected_message(err), None, 2, as_json)
    if standalone_mode:
        sys.exit(code)
    return code


class GuardedGroup(TyperGroup):
    """The app's command group: every failure becomes one line (see the module docstring)."""

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True,
             **extra):
        return run_guarded(super().main, args, standalone_mode, prog_name=prog_name,
                           complete_var=complete_var, **extra)
