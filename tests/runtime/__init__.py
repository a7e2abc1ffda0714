"""Tests of the runtime (companion/runtime/): the daemon's clock and its loop against the SITL."""
