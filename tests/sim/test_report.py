"""The JSON flight report: what a user reads after a SITL run."""

import json
import math

import numpy as np
import pytest

from companion.configfiles.reader import load_species
from sim.judge import Judge
from sim.report import ReportBuilder

DT = 0.02


@pytest.fixture(scope="module")
def species():
    return load_species()


def mission(report, judge, animals):
    """Sit 10 s on the ground, climb to 40 m at 2 m/s, fly 600 m east at 5 m/s
    (through an elephant's keep-out at east 300), land at 1 m/s."""
    animals = np.asarray(animals, dtype=float)
    t, pos = 0.0, [0.0, 0.0, 0.0]
    phases = [(10.0, (0.0, 0.0, 0.0), False), (20.0, (0.0, 0.0, -2.0), True),
              (120.0, (0.0, 5.0, 0.0), True), (40.0, (0.0, 0.0, 1.0), True), (5.0, (0.0, 0.0, 0.0), False)]
    for duration, vel, airborne in phases:
        for _ in range(int(round(duration / DT))):
            t += DT
            pos = [p + v * DT for p, v in zip(pos, vel)]
            judge.step(t, pos, vel, animals)
            report.sample(t, pos, airborne)
    return t


def build(species, **kw):
    judge = Judge(["elephant-1", "giraffe-1"], ["african_elephant", "giraffe"], species)
    report = ReportBuilder(judge, scenario="unit", flavor="px4", seed=1, **kw)
    end = mission(report, judge, [(0.0, 300.0, 0.0), (400.0, 300.0, 0.0)])
    return report, end


@pytest.fixture(scope="module")
def flown(species):
    return build(species)


def test_report_counts_disturbances_and_lists_each_with_time_animal_and_distance(flown):
    # Given the report of a flight at 5 m/s through an elephant's keep-out
    report, _ = flown

    # When it is read
    data = report.to_dict()

    # Then it counts one disturbance, with when, which animal and how close
    assert data["disturbances"] == 1
    (event,) = data["events"]["disturbances"]
    assert event["animal_id"] == "elephant-1" and event["species"] == "african_elephant"
    assert event["t_s"] == pytest.approx(30.0 + 200.0 / 5.0, abs=DT + 1e-6)
    assert event["distance_m"] == pytest.approx(math.hypot(100.0, 40.0), abs=0.2)
    # And one protocol event: too fast inside the elephant's ring
    assert data["protocol_events"] == 1                     # 5 m/s inside the elephant's ring
    assert data["events"]["protocol"][0]["kind"] == "too_fast"


def test_report_gives_each_animals_closest_approach_against_its_alert_radius(flown):
    # Given the report of a flight over an elephant and 400 m past a giraffe
    report, _ = flown

    # When its animals are read
    elephant, giraffe = report.to_dict()["animals"]

    # Then the elephant's closest approach falls inside its alert radius, the giraffe's outside its own
    assert elephant["id"] == "elephant-1" and elephant["alert_radius_m"] == 100.0
    assert elephant["min_distance_m"] == pytest.approx(40.0, abs=0.01)
    assert elephant["margin_m"] == pytest.approx(-60.0, abs=0.01)
    assert elephant["disturbances"] == 1
    assert giraffe["min_horizontal_m"] == pytest.approx(400.0, abs=0.01)
    assert giraffe["min_distance_m"] == pytest.approx(math.hypot(400.0, 40.0), abs=0.01)
    assert giraffe["margin_m"] > 0 and giraffe["disturbances"] == 0


def test_report_summarises_the_path_and_the_flight_time(flown):
    # Given the report of a three-minute flight 40 m up, 600 m east and back down
    report, end = flown

    # When it is read
    data = report.to_dict()

    # Then it gives the flight time, the distance flown, the highest point, the box flown in, take-off and landing
    assert data["flight_time_s"] == pytest.approx(180.0, abs=2 * DT)
    assert data["sim_time_s"] == pytest.approx(end - DT, abs=1e-6)
    path = data["path"]
    assert path["distance_flown_m"] == pytest.approx(40.0 + 600.0 + 40.0, rel=1e-6)
    assert path["max_altitude_m"] == pytest.approx(40.0, abs=1e-6)
    assert path["bounding_box"] == pytest.approx(
        {"north_min_m": 0.0, "north_max_m": 0.0, "east_min_m": 0.0, "east_max_m": 600.0}, abs=1e-6)
    assert path["takeoff_t_s"] == pytest.approx(10.0 + DT) and path["landing_t_s"] == pytest.approx(190.0 + DT)
    # And a track sampled once a second, ending where the drone ended
    track = np.array(path["track"])
    assert path["track_columns"] == ["t_s", "north_m", "east_m", "down_m"]
    assert np.diff(track[:-1, 0]) == pytest.approx(1.0, abs=DT + 1e-6)
    assert track[-1, 2] == pytest.approx(600.0) and track[-1, 0] == pytest.approx(end, abs=1e-3)


def test_a_long_track_is_thinned_to_stay_small(species):
    # Given the report of a flight, kept to 50 track points
    report, _ = build(species, max_track_points=50)

    # When its path is read
    path = report.to_dict()["path"]

    # Then the track is thinned to about 50 points, from the first sample
    assert len(path["track"]) <= 51 and path["track_interval_s"] >= 4.0
    assert path["track"][0][0] == pytest.approx(DT)


def test_failsafes_from_the_autopilot_are_listed_and_counted(species):
    # Given the report of a flight
    report, _ = build(species)

    # When the autopilot reports a failsafe, with what it said and where the drone was (NED, 40 m up)
    report.failsafe(95.5, "offboard control lost", mode="rtl", statustext="Failsafe: offboard control lost, rtl",
                    drone_ned=(12.0, 340.0, -40.0))

    # Then the report counts it and lists it as the autopilot gave it, its position as north, east and altitude
    data = report.to_dict()
    assert data["failsafes"] == 1
    assert data["events"]["failsafes"] == [{
        "t_s": 95.5, "what": "offboard control lost", "mode": "rtl",
        "statustext": "Failsafe: offboard control lost, rtl",
        "position": {"north_m": 12.0, "east_m": 340.0, "alt_m": 40.0}}]


def test_report_is_written_as_strict_json(flown, tmp_path):
    # Given the report of a flight
    report, _ = flown

    # When it is written to a file
    out = report.write(tmp_path / "report.json")

    # Then the file is strict JSON holding the report
    data = json.loads(out.read_text())
    assert data == json.loads(json.dumps(report.to_dict()))
    assert data["scenario"] == "unit" and data["flavor"] == "px4"


def test_an_empty_report_is_still_valid_json(species, tmp_path):
    # Given a report of nothing flown
    judge = Judge(["g"], ["giraffe"], species)
    report = ReportBuilder(judge)

    # When it is written
    data = json.loads(report.write(tmp_path / "empty.json").read_text())

    # Then it is valid JSON with zero counts and nothing measured
    assert data["flight_time_s"] == 0.0 and data["disturbances"] == 0
    assert data["animals"][0]["min_distance_m"] is None          # never measured
    assert data["path"]["track"] == [] and data["path"]["bounding_box"] is None


def landing_of(samples):
    """`path.landing_t_s` after (airborne, armed) samples one second apart."""
    report = ReportBuilder(Judge([], [], load_species()))
    for t, (airborne, armed) in enumerate(samples):
        report.sample(float(t), (0.0, 0.0, -10.0 if airborne else 0.0), airborne, armed)
    return report.to_dict()["path"]["landing_t_s"]


GROUND, ARMED_ON_GROUND, FLYING = (False, False), (False, True), (True, True)


@pytest.mark.parametrize("samples, landing", [
    ([GROUND, ARMED_ON_GROUND, FLYING, FLYING], None),                        # still in the air
    ([GROUND, FLYING, ARMED_ON_GROUND, FLYING, FLYING], None),                # touch and go
    ([GROUND, FLYING, FLYING, ARMED_ON_GROUND, ARMED_ON_GROUND], None),       # down, not yet disarmed
    ([GROUND, ARMED_ON_GROUND, GROUND], None),                                # never flew
    ([GROUND, FLYING, FLYING, ARMED_ON_GROUND, GROUND], 3.0),                 # landed and disarmed
    ([GROUND, FLYING, ARMED_ON_GROUND, FLYING, ARMED_ON_GROUND, GROUND], 4.0),  # the last touchdown counts
])
def test_landing_time_is_set_only_once_on_the_ground_and_disarmed_after_flying(samples, landing):
    # Given a flight sampled as (airborne, armed) once a second
    # When its report is read
    # Then the landing time is the last touchdown when it ended down and disarmed, else None
    assert landing_of(samples) == landing
