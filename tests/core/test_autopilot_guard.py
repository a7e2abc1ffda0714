"""The per-flavor table of what the companion writes into the autopilot, the return
altitude above the lids the return may cross, and FENCE_TYPE's merge with a fence in use."""

import pytest

from companion.configfiles.reader import load_species
from companion.core.autopilot_guard import (
    FENCE_TYPE_ZONES,
    TABLE,
    fence_type,
    overflight_height_m,
    params_for,
    return_altitude_m,
)
from companion.core.guard_config import AutopilotGuardConfig

SPECIES = load_species()


def test_px4_holds_on_offboard_and_rc_loss_and_at_a_geofence_breach():
    values = {p.name: p.value for p in TABLE["px4"]}
    assert values["COM_OBL_RC_ACT"] == 5 and values["NAV_RCL_ACT"] == 1 and values["GF_ACTION"] == 2
    assert values["RTL_TYPE"] == 0 and values["RTL_RETURN_ALT"] is None        # worked out in flight


def test_ardupilot_writes_no_loss_action_and_never_writes_oa_type():
    table = {p.name: p for p in TABLE["ardupilot"]}
    assert not {"FS_GCS_ENABLE", "SYSID_MYGCS", "GUID_TIMEOUT"} & set(table)
    assert table["OA_TYPE"].kind == "check" and table["FENCE_ENABLE"].kind == "after_fence"
    assert table["FENCE_ACTION"].value == 4 and table["RTL_ALT"].scale == 100.0


def test_switching_a_feature_off_drops_its_parameters():
    names = [p.name for p in params_for("px4", ["fence", "rally"])]
    assert names == ["GF_ACTION", "RTL_TYPE"]
    assert params_for("nuttx", ["fence"]) == ()
    assert all(f in ("loss_action", "return_altitude", "fence", "rally") for f in
               [p.feature for table in TABLE.values() for p in table])
    assert AutopilotGuardConfig().enabled is False          # off unless configured


@pytest.mark.parametrize("original, enabled, expected", [
    (7, False, FENCE_TYPE_ZONES),            # the fence was off: its 300 m circle about home stays off
    (7, True, 7), (3, True, 7), (0, True, 4),
])
def test_fence_type_is_only_our_zones_unless_the_fence_was_already_in_use(original, enabled, expected):
    assert fence_type(original, enabled) == expected


def test_only_species_that_may_be_overflown_have_a_height_to_clear():
    assert overflight_height_m(SPECIES.get("laughing_gull")) == 91.0     # overflight allowed, lid 91 m
    assert overflight_height_m(SPECIES.get("elephant")) is None          # never
    assert overflight_height_m(SPECIES.get("humpback_hawaii")) == 305.0  # a sphere: above its radius


def test_the_return_goes_above_every_lid_it_may_cross_within_the_cap_and_never_below_the_autopilots():
    seen = [SPECIES.get("laughing_gull"), SPECIES.get("elephant"), SPECIES.get("weddell_seal")]
    assert return_altitude_m(seen, floor_m=60.0, cap_m=120.0, margin_m=5.0) == (96.0, ())
    assert return_altitude_m([SPECIES.get("weddell_seal")], 60.0, 120.0, 5.0) == (60.0, ())   # never lowered
    altitude, capped = return_altitude_m([SPECIES.get("humpback_hawaii")], 60.0, 120.0, 5.0)
    assert altitude == 60.0 and capped == ("humpback_hawaii",)          # its keep-out goes into the fence
