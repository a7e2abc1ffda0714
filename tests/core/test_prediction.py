"""Swept keep-outs of moving animals: the region an animal can reach over the
horizon while the drone could be near it, sized by species, uncertainty,
stopping distance and margin; groups take their most sensitive member."""

import math
from dataclasses import replace

import numpy as np
import pytest

from companion.core.prediction import (
    AnimalZone,
    SweepParams,
    animal_zones,
    groups_of,
    horizontal_keepout_m,
    sweep,
    sweep_horizon_s,
)
from companion.core.species import Species, SpeciesTable
from companion.core.tracks import PredictedAnimal

ELK = Species("elk", alert_radius_m=100.0, min_altitude_m=60.0, max_approach_speed_m_s=2.0,
              provenance="test", confidence="high")
TERN = Species("tern", alert_radius_m=50.0, min_altitude_m=30.0, overflight_allowed=True,
               provenance="test", confidence="high")
WHALE = Species("whale", alert_radius_m=100.0, min_altitude_m=100.0, sphere=True,
                provenance="test", confidence="high")
SKITTISH = Species("skittish", alert_radius_m=200.0, min_altitude_m=120.0, max_approach_speed_m_s=1.0,
                   caution_radius_m=500.0, provenance="test", confidence="high")
SPECIES = SpeciesTable({s.name: s for s in (ELK, TERN, WHALE, SKITTISH)})

FLIGHT_DOWN_M = -40.0      # 40 m above the origin; animals stand at down 0


def animal(north=0.0, east=0.0, vn=0.0, ve=0.0, species="elk", key=1, sigma=0.0, growth=0.0,
           confidence=1.0, override=None, t=0.0, vsigma=0.0) -> PredictedAnimal:
    return PredictedAnimal(t, north, east, 0.0, vn, ve, key=(0, key), species=species, confidence=confidence,
                           sigma_m=sigma, sigma_growth_m_s=growth, age_s=0.0, alert_radius_override_m=override,
                           velocity_sigma_m_s=vsigma)


def zone_of(a: PredictedAnimal, **kw) -> AnimalZone:
    (z,) = animal_zones([a], SPECIES, flight_down_m=kw.pop("flight_down_m", FLIGHT_DOWN_M), **kw)
    return z


def covered(discs, north, east) -> bool:
    return any(math.hypot(north - d.north_m, east - d.east_m) <= d.radius_m for d in discs)


class TestKeepoutAtFlightHeight:
    def test_cylinder_keeps_its_radius_below_the_lid(self):
        assert horizontal_keepout_m(ELK, 40.0) == 100.0

    def test_no_overflight_means_the_radius_holds_above_the_lid_too(self):
        assert horizontal_keepout_m(ELK, 80.0) == 100.0

    def test_overflight_allowed_above_min_altitude_does_not_block(self):
        # Given a tern, which the drone may overfly above 30 m
        # Then its keep-out holds just below 30 m and is gone at 30 m
        assert horizontal_keepout_m(TERN, 29.0) == 50.0
        assert horizontal_keepout_m(TERN, 30.0) == 0.0

        # And at 35 m its zone does not block and is not swept
        z = zone_of(animal(species="tern"), flight_down_m=-35.0)
        assert not z.blocks and z.keepout_m == 0.0
        assert sweep([z], SweepParams(), 0.0) == ()

    def test_sphere_keeps_its_horizontal_section_at_the_flight_height(self):
        assert horizontal_keepout_m(WHALE, 60.0) == pytest.approx(80.0)      # sqrt(100² - 60²)
        assert horizontal_keepout_m(WHALE, 100.0) == 0.0

    def test_alert_radius_override_widens_but_never_shrinks(self):
        assert horizontal_keepout_m(ELK, 40.0, override_m=150.0) == 150.0
        assert horizontal_keepout_m(ELK, 40.0, override_m=20.0) == 100.0

    def test_low_confidence_detection_gets_the_unknown_row(self):
        # When an elk is detected with low confidence
        z = zone_of(animal(species="elk", confidence=0.2))

        # Then it gets the unknown species' row
        assert z.species == "unknown" and z.keepout_m == 150.0


class TestGroups:
    def test_chain_of_close_animals_is_one_group(self):
        # Given four animals 25 m apart but the last, with a 30 m link
        pts = np.array([[0, 0], [25, 0], [50, 0], [200, 0]], dtype=float)

        # Then the chain is one group and the last alone another
        assert groups_of(pts, 30.0).tolist() == [0, 0, 0, 1]

    @pytest.mark.parametrize("seed", range(40))
    def test_groups_are_the_connected_components_numbered_by_their_lowest_index(self, seed):
        # Given random animals, some in clusters, and the components of the "within the link" graph
        # found by label propagation to each component's lowest index, numbered densely
        rng = np.random.default_rng(seed)
        n = int(rng.integers(1, 30))
        pts = rng.normal(0, 60, (n, 2)) + rng.integers(0, 3, (n, 1)) * 100.0
        close = ((pts[:, None, :] - pts[None, :, :]) ** 2).sum(axis=2) <= 30.0 ** 2
        labels = np.arange(n)
        while not np.array_equal(new := np.where(close, labels[None, :], n).min(axis=1), labels):
            labels = new
        want = np.unique(labels, return_inverse=True)[1].tolist()

        # Then groups_of labels them alike
        assert groups_of(pts, 30.0).tolist() == want

    def test_group_zone_is_set_by_its_most_sensitive_member(self):
        # Given an elk and a skittish animal 14 m apart
        elk, skittish = animal(0, 0, key=1), animal(10, 10, species="skittish", key=2)

        # When their zones are made with a 30 m link
        z_elk, z_sk = animal_zones([elk, skittish], SPECIES, flight_down_m=FLIGHT_DOWN_M, group_link_m=30.0)

        # Then they are one group, zoned as the skittish one, each keeping its own name
        assert z_elk.group == z_sk.group
        for z in (z_elk, z_sk):
            assert (z.keepout_m, z.caution_m, z.max_approach_speed_m_s) == (200.0, 500.0, 1.0)
        assert z_elk.species == "elk"             # members keep their own names

    def test_animals_far_apart_keep_their_own_zones(self):
        # When an elk and a skittish animal 500 m apart are zoned
        z_elk, z_sk = animal_zones([animal(0, 0, key=1), animal(500, 0, species="skittish", key=2)],
                                   SPECIES, flight_down_m=FLIGHT_DOWN_M, group_link_m=30.0)

        # Then each keeps its own zone
        assert z_elk.group != z_sk.group
        assert z_elk.keepout_m == 100.0 and z_elk.max_approach_speed_m_s == 2.0

    def test_an_overflyable_animal_in_a_blocking_group_blocks(self):
        # When a tern stands 5 m from an elk, and the drone flies above the tern's floor
        z_tern, _ = animal_zones([animal(0, 0, species="tern", key=1), animal(5, 0, key=2)],
                                 SPECIES, flight_down_m=-35.0)

        # Then the tern blocks as the elk does
        assert z_tern.blocks and z_tern.keepout_m == 100.0


class TestSweep:
    P = SweepParams(horizon_s=20.0, sigma_scale=2.0, margin_m=5.0, stopping_m=6.25, drone_speed_m_s=5.0)

    def test_standing_animal_blocks_one_disc_sized_by_keepout_uncertainty_stopping_and_margin(self):
        # Given a standing elk, 3 m uncertain and growing 0.5 m/s
        z = zone_of(animal(sigma=3.0, growth=0.5))

        # When it is swept
        (d,) = sweep([z], self.P, 0.0)

        # Then it blocks one disc of 100 + 2 × (3 + 0.5 × 20) + 6.25 + 5, sigma as it will have grown by the horizon
        assert (d.north_m, d.east_m) == (0.0, 0.0)
        assert d.radius_m == pytest.approx(100 + 26 + 6.25 + 5)

    def test_moving_animal_sweep_covers_its_whole_predicted_track(self):
        # Given an elk walking east at 3 m/s, uncertain
        z = zone_of(animal(0, 0, vn=0.0, ve=3.0, sigma=2.0, growth=0.5))

        # When it is swept
        discs = sweep([z], self.P, 0.0, vehicle_ne=(0.0, 0.0))

        # Then the discs cover every point the animal might be within its radius, all along its track
        assert len(discs) > 1
        rng = np.random.default_rng(1)
        for t in np.linspace(0.0, 20.0, 81):
            need = self.P.radius_m(z, t)
            east = 3.0 * t
            for angle in rng.uniform(0, 2 * math.pi, 8):
                assert covered(discs, need * math.sin(angle), east + need * math.cos(angle))

    def test_sweep_blocks_the_future_path_not_only_the_present_position(self):
        # Given an elk walking east at 4 m/s: 80 m further east in 20 s
        z = zone_of(animal(0, 0, ve=4.0))

        # When it is swept
        discs = sweep([z], self.P, 0.0, vehicle_ne=(0.0, -50.0))

        # Then the discs cover where it will be, outside today's disc
        radius_now = self.P.radius_m(z, 0.0)
        assert not math.hypot(0, 150.0) <= radius_now          # outside today's disc ...
        assert covered(discs, 0.0, 150.0)                     # ... but the animal gets there

    def test_a_disc_the_drone_cannot_reach_before_the_animal_passes_is_dropped(self):
        # Given an elk 400 m away walking away at 4 m/s: the drone (5 m/s, 2 m/s inside the elk's
        # 200 m caution ring) cannot catch up with where it will be
        z = zone_of(animal(400.0, 0.0, vn=4.0))

        # When it is swept with and without the vehicle
        discs = sweep([z], self.P, 0.0, vehicle_ne=(0.0, 0.0))
        everything = sweep([z], self.P, 0.0)                           # no vehicle: keep them all

        # Then only the discs the drone could reach in time are kept, and the present always
        assert len(everything) > len(discs)
        assert discs[0].time_s == 0.0 and discs[0].north_m == 400.0    # the present is always kept
        half_step = (everything[1].time_s - everything[0].time_s) / 2
        for d in everything[1:]:
            gap = d.north_m - d.radius_m
            ring = min(gap, 200.0 - d.radius_m)
            reachable = (gap - ring) / 5.0 + ring / 2.0 <= d.time_s + half_step
            assert (d in discs) == reachable

    def test_walking_herd_is_swept_for_as_long_as_the_drone_needs_to_pass_it(self):
        # Given a long maximum horizon
        p = replace(self.P, max_horizon_s=300.0)

        # When an elk walks south at 1.2 m/s
        z = zone_of(animal(0.0, 0.0, vn=-1.2, vsigma=0.3))

        # Then there is no racing its front: crossing its 200 m caution ring at its 2 m/s
        # approach speed takes 200 s, so the sweep reaches 200 s x 1.2 m/s = 240 m ahead, and not behind
        assert sweep_horizon_s(z, p) == pytest.approx(200.0)
        discs = sweep([z], p, 0.0)
        assert covered(discs, -240.0, 0.0) and not covered(discs, 0.0 + p.radius_m(z, 20.0) + 10.0, 0.0)

        # And no longer than the maximum horizon
        assert sweep_horizon_s(z, replace(p, max_horizon_s=120.0)) == 120.0

    def test_velocity_noise_of_a_standing_animal_does_not_stretch_its_sweep(self):
        # Given a long maximum horizon
        p = replace(self.P, max_horizon_s=300.0)

        # When a standing animal's velocity is within its noise, or barely moving
        noisy = zone_of(animal(0.0, 0.0, vn=0.5, vsigma=0.3))       # 0.5 m/s < 2 sigma

        # Then it is swept only over the normal horizon
        assert sweep_horizon_s(noisy, p) == 20.0
        assert sweep_horizon_s(zone_of(animal(0.0, 0.0, vn=0.15)), p) == 20.0

    def test_uncertainty_stops_growing_at_horizon_s_on_a_long_sweep(self):
        # Given a long maximum horizon
        p = replace(self.P, max_horizon_s=300.0)

        # When a walking elk with growing uncertainty is swept
        z = zone_of(animal(0.0, 0.0, ve=2.0, vsigma=0.1, sigma=1.0, growth=1.0))

        # Then its discs stop growing once the normal horizon is reached
        radii = [d.radius_m for d in sweep([z], p, 0.0)]
        spacing_pad = max(radii) - p.radius_m(z, 20.0)
        assert 0.0 <= spacing_pad < 0.05 * max(radii)

    def test_radius_grows_along_the_horizon_with_the_uncertainty(self):
        # Given an elk walking east at 5 m/s, its uncertainty growing at 1 m/s
        z = zone_of(animal(0, 0, ve=5.0, sigma=1.0, growth=1.0))

        # When it is swept
        discs = sweep([z], self.P, 0.0)

        # Then the discs grow along the horizon with the uncertainty
        radii = [d.radius_m for d in discs]
        assert radii == sorted(radii) and radii[-1] - radii[0] > 25.0     # 2 sigma x 1 m/s x ~20 s

    def test_horizon_zero_is_the_present_only(self):
        # Given an elk walking east
        z = zone_of(animal(0, 0, ve=5.0))

        # When it is swept with no horizon and no margin
        (d,) = sweep([z], SweepParams(horizon_s=0.0, margin_m=0.0), 0.0)

        # Then it is one disc: its keep-out now
        assert d.radius_m == pytest.approx(100.0)

    def test_bad_parameters_are_named(self):
        with pytest.raises(ValueError, match="horizon_s"):
            SweepParams(horizon_s=math.nan)
        with pytest.raises(ValueError, match="flight_down_m"):
            animal_zones([animal()], SPECIES, flight_down_m=math.inf)
