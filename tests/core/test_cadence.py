"""The setpoint stream's cadence (companion.core.cadence): one per period, late ticks keep it."""

from companion.core.cadence import Cadence


def test_one_setpoint_per_period_and_a_late_tick_keeps_the_cadence():
    cadence = Cadence(20.0)
    assert cadence.take(0.0) and cadence.since_s == 0.0
    assert not cadence.take(0.03)                  # 30 ms: not due
    assert cadence.take(0.06)                      # 10 ms late: the next is still due at 0.10
    assert not cadence.due(0.09) and cadence.take(0.10)


def test_a_tick_later_than_a_period_restarts_the_cadence_from_now():
    cadence = Cadence(20.0)
    cadence.take(0.0)
    assert cadence.take(0.5)                       # 450 ms late
    assert not cadence.take(0.52) and cadence.take(0.55)
    assert cadence.since_s == 0.0                  # the stream started at 0
