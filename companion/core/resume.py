"""A companion that starts with the vehicle already armed: a restart mid-flight
(or a vehicle someone else armed). It never arms, takes off or switches modes
then; it says what it found and, as `mission.resume` says, takes over again
only once the vehicle is in its own mode (OFFBOARD / GUIDED: the pilot's
choice, or still there after a quick restart):

* `never`: it stays out (phase STOPPED) and only reports.
* `hold`: it keeps station where it finds itself, keeping animals out.
* `continue`: it flies the survey on from the waypoint nearest to the
  vehicle (a restarted daemon does not know how far the last one got).
"""

from __future__ import annotations

from companion.core.mission import Goal

RESUME_CHOICES = ("hold", "continue", "never")


def armed_at_start_text(mode_name: str, resume: str, in_command_mode: bool, command_mode: str) -> str:
    """The operator's notice (fits STATUSTEXT's 50 characters for the usual mode names)."""
    if resume == "never":
        return f"Armed in {mode_name}: companion stays out"
    if in_command_mode:
        return f"Armed in {mode_name}: companion resumes ({resume})"
    return f"Armed in {mode_name}: select {command_mode} to resume"


def resumed_goals(goals: tuple[Goal, ...], position: tuple[float, float, float],
                  resume: str) -> tuple[Goal, ...]:
    """What a resumed mission flies: the station here (`hold`), or the survey
    from its waypoint nearest to `position` on (`continue`)."""
    if resume == "hold" or not goals:
        return (Goal(*position, "station"),)
    north, east, _ = position
    nearest = min(range(len(goals)), key=lambda k: goals[k].horizontal_distance_m(north, east))
    return goals[nearest:]
