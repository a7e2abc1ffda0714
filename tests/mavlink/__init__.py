"""Tests of the MAVLink boundary (companion/mavlink/): dialect, codec, link, recorder and tlogs."""
