"""Tests of the command-line shells (companion/cli/): plan, run and replay, arguments to exit codes."""
