"""The short set of tools/chaos.py (issue 11): the companion killed (no
shutdown at all), stopped (SIGTERM) or restarted at seeded random moments of
the default and approaching-animal scenarios, both flavors, with the shipped
config (the autopilot guard on, resume: hold); the vehicle then flies on
alone for five minutes. Each: nobody disturbed, no descent inside a caution
ring, the vehicle holding, or down outside every ring. `tools/chaos.py
--runs N` draws many more."""

import random

import pytest

from companion.app.handover import restart_companion, stop_and_fly_on
from companion.app.lockstep import companion_config
from companion.configfiles.loader import load_config
from companion.configfiles.paths import default_config_path
from sim.scenario import load_scenario, scenarios_dir

FIVE_MINUTES_S = 300.0
RNG = random.Random(2026)
# (scenario, flavor, how, stop moment): moments drawn once, seeded, within the first 200 s of flight
CASES = [(name, flavor, how, round(RNG.uniform(35.0, 200.0), 1))
         for name, how in (("approaching_animal", "kill"), ("default", "term"), ("approaching_animal", "restart"))
         for flavor in ("px4", "ardupilot")]


@pytest.fixture(scope="module")
def shipped():
    return load_config(default_config_path())


@pytest.mark.parametrize("name, flavor, how, stop_at_s", CASES)
def test_the_animals_stay_safe_when_the_companion_dies_stops_or_restarts(shipped, name, flavor, how, stop_at_s):
    # Given a scenario flown with the shipped config
    scenario = load_scenario(scenarios_dir() / f"{name}.yaml")
    config = companion_config(scenario, shipped.config)

    # When the companion is killed, stopped or restarted at a random moment, and the vehicle flies on 5 min
    if how == "restart":
        stopped = stop_and_fly_on(scenario, flavor, config, stop_at_s=stop_at_s, how="kill", fly_on_s=2.0)
        again = restart_companion(stopped.world, config, shipped.species, run_s=FIVE_MINUTES_S)
        disturbances, descents, ends_well = (stopped.disturbances + again.disturbances, stopped.descents_in_ring,
                                             again.airborne or not stopped.in_caution_ring)
        assert "taking off" not in " ".join(again.said)         # a restart never takes off again
    else:
        outcome = stop_and_fly_on(scenario, flavor, config, stop_at_s=stop_at_s, how=how, fly_on_s=FIVE_MINUTES_S)
        disturbances, descents, ends_well = outcome.disturbances, outcome.descents_in_ring, outcome.safe

    # Then nobody is disturbed, the vehicle never descends inside a caution ring, and it ends safe
    assert disturbances == 0
    assert descents == 0.0
    assert ends_well
