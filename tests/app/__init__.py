"""Tests of the applications (companion/app/): the demo command and whole missions flown in lockstep."""
