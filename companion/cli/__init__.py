"""The command-line shells: parse arguments, call the layer below, map
errors to exit codes (0 ok, 1 failed, 2 bad input). Thin by design.
May import anything in `companion` and, through `companion.app`, `sim`.
"""
