"""Tests of the SITL stand-in (sim/): physics, autopilot flavors, detector, judge, world and server."""
