"""The MAVLink boundary: the wildlife dialect (wildlife.xml -> generated
dialect.py), the pure codec and translators (codec.py, values.py) and the one
module that opens pymavlink connections (link.py).

Nothing inward of this package sees a MAVLink message: it gets the plain
values of companion.core.messages and companion.core.telemetry.
"""
