"""The `companion` command line (entry point `companion.cli.main:main`).

Each subcommand lives in its own module, which exposes

    HELP: str                         one line for `companion --help`
    EXIT_CODES: str                   the `--help` epilog: what 0, 1 and 2 mean for it
    add_arguments(parser) -> None     its options
    run(args) -> int                  the exit code

and is registered by ONE line in COMMANDS below: to add `run` or `replay`, or
to replace `demo`, write the module and add/change its line.

Errors: a CompanionError (ConfigError, InvalidInput, LogError, ...) becomes
one line on stderr and exit code 2; a PlanningError (no path, blocked start
or goal) one line and exit code 1. No tracebacks for expected failures.
"""

from __future__ import annotations

import argparse
import importlib
import logging
import sys
from collections.abc import Sequence

from companion import __version__
from companion.core.errors import CompanionError, PlanningError

log = logging.getLogger(__name__)

# (subcommand, module). Order is the order `--help` lists them.
COMMANDS: tuple[tuple[str, str], ...] = (
    ("plan", "companion.cli.plan"),
    ("paper", "companion.studies.paper"),
    ("replay", "companion.cli.replay"),
    ("run", "companion.cli.run"),
    ("demo", "companion.app.demo"),
    ("sweep", "companion.cli.sweep"),
)

EXIT_OK = 0
EXIT_FAILED = 1       # ran, but the result is a failure (no path, benchmark mismatch)
EXIT_USAGE = 2        # bad input: config, arguments, files
EXIT_CODES = """exit codes (each COMMAND --help says what they mean for it):
  0  ok
  1  the mission failed or animals were disturbed (not with demo --classic, a baseline
     expected to disturb); no path; a replay that does not match
  2  bad input: config, scenario, log, connection string or arguments (one line names it)
  130  interrupted (Ctrl-C) outside a flight; a flight (demo, run) interrupted mid-mission
       stops cleanly, writes what it writes at the end, and exits 1: it did not complete"""


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="companion", description="Wildlife-safe MAVLink companion planner.",
                                     epilog=EXIT_CODES, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    parser.add_argument("-v", "--verbose", action="count", default=0, help="more log output (-vv: debug)")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for name, module_name in COMMANDS:
        module = importlib.import_module(module_name)
        p = sub.add_parser(name, help=module.HELP, description=module.HELP, epilog=module.EXIT_CODES,
                           formatter_class=argparse.RawDescriptionHelpFormatter)
        module.add_arguments(p)
        p.set_defaults(_module=module_name, _command=name)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    level = logging.WARNING - 10 * min(args.verbose, 2)
    logging.basicConfig(level=level, format="%(levelname)s %(name)s: %(message)s")
    module = importlib.import_module(args._module)
    try:
        return int(module.run(args))
    except PlanningError as exc:
        print(f"companion {args._command}: {exc}", file=sys.stderr)
        return EXIT_FAILED
    except CompanionError as exc:
        print(f"companion {args._command}: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except BrokenPipeError:           # `companion plan ... | head`
        return EXIT_OK
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    raise SystemExit(main())
