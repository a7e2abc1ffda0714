"""companion.core.roaming: a track's history tells an animal meandering in
its grazing area from one walking somewhere, and bounds where the first goes."""

import math
import random

import pytest

from companion.core.prediction import AnimalZone, SweepParams, sweep, sweep_horizon_s
from companion.core.roaming import Roam, RoamHistory

WINDOW_S = 60.0


def history_of(path, every_s=0.2, window_s=WINDOW_S):
    """A RoamHistory fed like TrackTable feeds it: (t, n, e, speed) reports."""
    history = RoamHistory()
    for t, n, e, speed in path(every_s):
        history = history.add(t, n, e, speed, window_s)
    return history


def straight(speed=1.5, seconds=90.0):
    def path(dt):
        return [(k * dt, 0.0, speed * k * dt, speed) for k in range(int(seconds / dt))]
    return path


def random_walk(speed=1.9, half_box=50.0, seconds=90.0, seed=4):
    """Turns up to 60 degrees every 2 s, bounces back into its box (like sim's random walk)."""
    def path(dt):
        rng, heading, n, e, out = random.Random(seed), 0.0, 0.0, 0.0, []
        for k in range(int(seconds / dt)):
            if k % int(2.0 / dt) == 0:
                heading += rng.uniform(-math.pi / 3, math.pi / 3)
                if abs(n) > half_box or abs(e) > half_box:
                    heading = math.atan2(-e, -n)
            n += speed * math.cos(heading) * dt
            e += speed * math.sin(heading) * dt
            out.append((k * dt, n, e, speed))
        return out
    return path


def test_an_animal_walking_somewhere_does_not_meander():
    assert history_of(straight()).meander(1.5, WINDOW_S) is None


def test_a_random_walker_meanders_inside_the_area_its_history_covers():
    # Given a walker at 1.9 m/s turning every 2 s inside a 100 m box, for 90 s
    history = history_of(random_walk())

    # Then it meanders, and its roamed area is about its box: not the 114 m a straight line would reach in 60 s
    roam = history.meander(1.9, WINDOW_S)
    assert isinstance(roam, Roam)
    assert 10.0 < roam.extent_m < 90.0 and roam.span_s == pytest.approx(WINDOW_S)
    assert math.hypot(roam.north_m, roam.east_m) < 60.0


def test_too_short_a_history_says_nothing():
    assert history_of(random_walk(seconds=40.0)).meander(1.9, WINDOW_S) is None


def test_a_charge_after_grazing_is_a_new_walk_not_a_meander():
    # Given a grazer meandering slowly, then charging at 5 m/s
    history = history_of(random_walk(speed=0.5))
    assert history.meander(0.5, WINDOW_S) is not None
    # Then the charge is not taken for meandering
    assert history.meander(5.0, WINDOW_S) is None


def test_the_reach_grows_like_a_random_walk_and_never_beyond_walking_straight_out():
    roam = Roam(0.0, 0.0, 30.0, 60.0)
    assert roam.reach_m(240.0, 1.9) == pytest.approx(60.0)          # 4x the time: 2x the spread
    assert roam.reach_m(30.0, 1.9) == pytest.approx(30.0)           # never less than what was seen
    assert roam.reach_m(10_000.0, 0.01) == pytest.approx(30.0 + 100.0)          # slow: walking out is less


def test_a_zero_window_turns_it_off():
    assert history_of(random_walk(), window_s=0.0).meander(1.9, 0.0) is None


def zone(roam):
    return AnimalZone(0.0, 0.0, 0.0, 0.0, 1.9, 0.0, key=(1, 7), species="zebra", group=0, sigma_m=2.0,
                      sigma_growth_m_s=0.5, blocks=True, keepout_m=100.0, caution_m=200.0,
                      max_approach_speed_m_s=2.0, forbid_descent=True, roam=roam)


def test_a_meandering_animal_is_swept_over_the_short_horizon_plus_its_roamed_area():
    params = SweepParams(horizon_s=20.0, max_horizon_s=300.0, margin_m=5.0)
    walker, meanderer = zone(None), zone(Roam(10.0, -5.0, 30.0, 60.0))
    # A walker heading east is swept for minutes; the meanderer only over the short horizon
    assert sweep_horizon_s(walker, params) > 100.0
    assert sweep_horizon_s(meanderer, params) == 20.0
    # ... and gets one disc over its roamed area: its 30 m spread over 60 s grown to the 200 s the drone
    # could be near it (x sqrt(200/60)), plus the keep-out radius
    discs = sweep([meanderer], params, now=0.0)
    roamed = [d for d in discs if (d.north_m, d.east_m) == (10.0, -5.0)]
    reach = 30.0 * math.sqrt(200.0 / 60.0)
    assert len(roamed) == 1 and roamed[0].radius_m == pytest.approx(reach + params.radius_m(meanderer, 0.0))
    assert max(d.east_m for d in discs) < 1.9 * 20.0 + 1.0           # not a 570 m band east


def test_a_standing_animals_jitter_is_no_roaming():
    # Given an animal standing (velocity noise only) whose history happens to look like a meander
    standing = AnimalZone(0.0, 0.0, 0.0, 0.0, 0.05, 0.0, key=(1, 8), species="zebra", group=0, sigma_m=2.0,
                          sigma_growth_m_s=0.5, blocks=True, keepout_m=100.0, caution_m=200.0,
                          max_approach_speed_m_s=2.0, forbid_descent=True, velocity_sigma_m_s=0.1,
                          roam=Roam(1.0, 1.0, 3.0, 60.0))
    # Then it gets no roamed-area disc, only its short sweep, as any standing animal
    discs = sweep([standing], SweepParams(horizon_s=20.0, max_horizon_s=300.0), now=0.0)
    assert discs and all((d.north_m, d.east_m) != (1.0, 1.0) for d in discs)
