"""The animal world model shared by the SITL stand-in and replay.

What a scenario says about its animals (`specs`), how groups move (`motion`,
`field`: positions and velocities as pure functions of time) and the YAML
schema of an `animals:` list (`schema`). Pure: no files, no clock.
May import: `companion.core` (errors, species), `companion.configfiles.mapping`
(the key-naming reader, no I/O), numpy.
"""
