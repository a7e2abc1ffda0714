<?xml version="1.0"?>
<!--
  Wildlife dialect: common.xml plus ANIMAL_TRACK, the message an onboard
  animal detector sends to the wildlife companion planner.
  Documentation for detector vendors: docs/animal_track.md.

  Message id 15500: a private dialect may use any range (MAVLink dev guide,
  "Message/Enum/Command ID ranges", mavlink-devguide en/guide/define_xml_element.md),
  so we pick one clear of every id in pymavlink's all.xml and of every range
  all.xml and the dev guide list (0-255 MAVLink 1; common 300-10000 plus Open
  Drone ID 12900-12920; uAvionix 10001-10999; ardupilotmega 11000-11999;
  ASLUAV 8000-8999; test 17000, python_array_test 17150-17158; icarous
  42000-42999; cubepilot 50000-50099; ras_a/csAirLink/marsh/stemstudios
  51000-52619; reserved 52100-52499 and 53000-53999; storm32/AVSSUAS
  60000-60099). tests/mavlink/test_dialect.py proves the id is unused.
  Regenerate companion/mavlink/dialect.py with: python tools/gen_dialect.py
-->
<mavlink>
  <include>common.xml</include>
  <enums>
    <enum name="ANIMAL_TRACK_FLAGS" bitmask="true">
      <description>Status bits of an ANIMAL_TRACK.</description>
      <entry value="1" name="ANIMAL_TRACK_FLAGS_LOST">
        <description>The detector has lost this track: the receiver drops it now instead of waiting for it to time out. Position fields repeat the last estimate.</description>
      </entry>
      <entry value="2" name="ANIMAL_TRACK_FLAGS_COASTED">
        <description>No fresh detection backs this report: the position is the tracker's prediction. Informational; pos_std should already reflect the extra uncertainty.</description>
      </entry>
    </enum>
  </enums>
  <messages>
    <message id="15500" name="ANIMAL_TRACK">
      <description>One tracked animal, as estimated by an onboard or ground detector. Broadcast (no target): send one message per track at 1-10 Hz per track, and once with ANIMAL_TRACK_FLAGS_LOST when a track ends.</description>
      <field type="uint64_t" name="time_usec" units="us">Time of the observation (not of sending), microseconds since the UNIX epoch (clocks synchronised, e.g. the detector runs on the companion computer or uses NTP/GPS time). 0 = unknown: the receiver uses the arrival time.</field>
      <field type="uint32_t" name="track_id">Track identifier, unique per sending component and stable while the track lives. Reusing an id after LOST starts a new track.</field>
      <field type="char[24]" name="species">Species as a lower_snake_case name matching the keys of configs/species.yaml, e.g. "african_elephant". NUL-padded. Unknown names fall back to the receiver's most cautious species.</field>
      <field type="uint8_t" name="frame" enum="MAV_FRAME">Frame of the position: MAV_FRAME_LOCAL_NED (1) uses x/y/z; MAV_FRAME_GLOBAL_INT (5) uses lat/lon/alt. Any other value is rejected.</field>
      <field type="float" name="x" units="m">North position about the autopilot's EKF origin (MAV_FRAME_LOCAL_NED only; else 0).</field>
      <field type="float" name="y" units="m">East position about the autopilot's EKF origin (MAV_FRAME_LOCAL_NED only; else 0).</field>
      <field type="float" name="z" units="m">Down position about the autopilot's EKF origin, of the animal's body on the ground (MAV_FRAME_LOCAL_NED only; else 0).</field>
      <field type="int32_t" name="lat" units="degE7">Latitude, WGS84 (MAV_FRAME_GLOBAL_INT only; else 0).</field>
      <field type="int32_t" name="lon" units="degE7">Longitude, WGS84 (MAV_FRAME_GLOBAL_INT only; else 0).</field>
      <field type="float" name="alt" units="m">Altitude above mean sea level (MAV_FRAME_GLOBAL_INT only; else 0).</field>
      <field type="float" name="vx" units="m/s">Velocity north (NED, both frames).</field>
      <field type="float" name="vy" units="m/s">Velocity east (NED, both frames).</field>
      <field type="float" name="vz" units="m/s">Velocity down (NED, both frames).</field>
      <field type="float" name="pos_std" units="m">Horizontal position uncertainty, 1-sigma, &gt;= 0.</field>
      <field type="float" name="vel_std" units="m/s">Horizontal velocity uncertainty, 1-sigma, &gt;= 0.</field>
      <field type="float" name="confidence">Classifier confidence that the animal is of `species`, 0..1.</field>
      <field type="float" name="alert_radius" units="m">Override of the species' alert radius for this animal (e.g. a mother with calf), &gt;= 0; 0 = no override.</field>
      <field type="uint8_t" name="flags" enum="ANIMAL_TRACK_FLAGS" display="bitmask">Status bits (ANIMAL_TRACK_FLAGS).</field>
    </message>
  </messages>
</mavlink>
