"""Wind: steady plus seeded gusts, a pure function of time."""

import math
import statistics

import pytest

from companion.core.errors import InvalidInput
from sim.physics.wind import VERTICAL_SIGMA_RATIO, Wind


def samples(wind, seconds=2000.0, dt=0.1):
    return [wind.sample(k * dt) for k in range(round(seconds / dt))]


def test_calm_air_is_exactly_zero_and_steady_wind_exactly_steady():
    assert Wind().sample(12.3) == (0.0, 0.0, 0.0)
    assert Wind().is_calm
    steady = Wind(steady_ned_m_s=(3.0, -1.0, 0.5))
    assert steady.sample(0.0) == steady.sample(99.0) == (3.0, -1.0, 0.5)
    assert not steady.is_calm


def test_same_seed_gives_the_same_wind_in_any_query_order():
    # Given two gusty winds built alike from the same seed
    a = Wind((1.0, 2.0, 0.0), gust_sigma_m_s=1.5, gust_tau_s=2.0, seed=42)
    b = Wind((1.0, 2.0, 0.0), gust_sigma_m_s=1.5, gust_tau_s=2.0, seed=42)

    # When one is asked forward in time and the other backward, one moment twice
    times = [0.0, 7.5, 3.25, 100.0, 3.25]
    forward = [a.sample(t) for t in times]
    backward = [b.sample(t) for t in reversed(times)][::-1]

    # Then both give the same wind at every moment, and the same moment gives the same gust
    assert forward == backward
    assert forward[2] == forward[4]


def test_different_seeds_give_different_gusts():
    # Given two gusty winds that differ only in their seed
    a = Wind(gust_sigma_m_s=1.0, seed=1)
    b = Wind(gust_sigma_m_s=1.0, seed=2)

    # Then they blow differently at the same moment
    assert a.sample(5.0) != b.sample(5.0)


def test_gusts_have_the_requested_mean_and_spread_and_weaker_vertical():
    # Given a steady wind with gusts of 1.2 m/s spread
    wind = Wind((2.0, -1.0, 0.0), gust_sigma_m_s=1.2, gust_tau_s=3.0, seed=5)

    # When it is sampled for over half an hour
    north, east, down = zip(*samples(wind))

    # Then it averages to the steady wind, spreads as asked horizontally, and less vertically
    assert statistics.fmean(north) == pytest.approx(2.0, abs=0.25)
    assert statistics.fmean(east) == pytest.approx(-1.0, abs=0.25)
    assert statistics.pstdev(north) == pytest.approx(1.2, rel=0.15)
    assert statistics.pstdev(east) == pytest.approx(1.2, rel=0.15)
    assert statistics.pstdev(down) == pytest.approx(1.2 * VERTICAL_SIGMA_RATIO, rel=0.15)


def test_gusts_decorrelate_over_about_the_time_constant():
    # Given gusts with a 2 s time constant, sampled for an hour
    tau = 2.0
    wind = Wind(gust_sigma_m_s=1.0, gust_tau_s=tau, seed=9)
    dt = 0.1
    north = [w[0] for w in samples(wind, seconds=4000.0, dt=dt)]
    mean = statistics.fmean(north)
    var = statistics.pvariance(north)

    def autocorrelation(lag_s):
        lag = round(lag_s / dt)
        pairs = zip(north[:-lag], north[lag:])
        return statistics.fmean((x - mean) * (y - mean) for x, y in pairs) / var

    # Then a gust is remembered over a fraction of the time constant, about 1/e of it after one, none after a few
    assert autocorrelation(0.2 * tau) > 0.7               # smooth over short times
    assert 0.15 < autocorrelation(tau) < 0.6              # exp(-1) = 0.37 for Gauss-Markov
    assert abs(autocorrelation(5.0 * tau)) < 0.2          # forgotten after a few tau


@pytest.mark.parametrize("kwargs", [
    dict(steady_ned_m_s=(0.0, float("nan"), 0.0)),
    dict(steady_ned_m_s=(1.0, 2.0)),
    dict(gust_sigma_m_s=-1.0),
    dict(gust_sigma_m_s=float("inf")),
    dict(gust_tau_s=0.0),
])
def test_bad_parameters_are_rejected_with_a_typed_error(kwargs):
    with pytest.raises(InvalidInput):
        Wind(**kwargs)


def test_non_finite_time_is_rejected():
    with pytest.raises(InvalidInput):
        Wind(gust_sigma_m_s=1.0).sample(math.nan)
