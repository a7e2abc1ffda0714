"""Typed failures that carry their data. One place (companion.core.safety for the
daemon, companion.cli.main for the command line) maps each to an action and a
message; nothing else catches them silently."""

from __future__ import annotations


class CompanionError(Exception):
    """Base of every error this package raises on purpose."""


class PlanningError(CompanionError):
    """The planner could not produce a usable path."""


class StartBlocked(PlanningError):
    """The start cell is blocked and no free cell is reachable from it."""

    def __init__(self, start: tuple[int, int], why: str = "start cell is blocked") -> None:
        super().__init__(f"{why}: start={start}")
        self.start = start


class GoalBlocked(PlanningError):
    """The goal cell is blocked and no free cell near it is reachable."""

    def __init__(self, goal: tuple[int, int], why: str = "goal cell is blocked") -> None:
        super().__init__(f"{why}: goal={goal}")
        self.goal = goal


class NoPath(PlanningError):
    """Start and goal are free but no path connects them."""

    def __init__(self, start: tuple[int, int], goal: tuple[int, int], expanded: int = 0) -> None:
        super().__init__(f"no path from {start} to {goal} ({expanded} cells expanded)")
        self.start = start
        self.goal = goal
        self.expanded = expanded


class PlannerCrashed(PlanningError):
    """The planner raised something unexpected (a bug). The navigator records
    this class in place of the bug's own, so safety maps it like any other
    planning failure and the vehicle holds."""


class InvalidInput(CompanionError, ValueError):
    """An argument has the wrong shape, dtype, range or a non-finite value.

    `name` is the argument, `value` what was passed."""

    def __init__(self, name: str, value: object, why: str) -> None:
        super().__init__(f"{name}={value!r}: {why}")
        self.name = name
        self.value = value
        self.why = why


class ConfigError(CompanionError):
    """A configuration or scenario file is unreadable or has a bad key."""

    def __init__(self, file: str, key: str, why: str) -> None:
        where = f"{file}: {key}" if key else str(file)
        super().__init__(f"{where}: {why}")
        self.file = str(file)
        self.key = key
        self.why = why


class LinkError(CompanionError, ValueError):
    """A connection string that is malformed or cannot be opened, or a
    transport that died. `connection` is the string, `why` what is wrong."""

    def __init__(self, connection: str, why: str) -> None:
        super().__init__(f"{connection}: {why}" if connection.strip() else f"{connection!r}: {why}")
        self.connection = connection
        self.why = why


class LogError(CompanionError):
    """A flight log cannot be read (unknown format, empty, no position)."""

    def __init__(self, file: str, why: str) -> None:
        super().__init__(f"{file}: {why}")
        self.file = str(file)
        self.why = why
