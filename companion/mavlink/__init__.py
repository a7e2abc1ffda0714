"""The MAVLink boundary: the wildlife dialect (wildlife.xml -> generated
dialect.py), the pure codec (codec.py: framing.py frames the bytes,
inbound.py translates received messages to values, outbound.py builds the
messages we send, protocol_codec.py does both for PARAM_* and MISSION_*) and
the one module that opens pymavlink connections (link.py).
The one driver loop (driver.py) runs the node over any transport
(transport.py: the protocol and an in-memory pipe; link.py;
companion.replay.feeder): the daemon, the lockstep runner and the replay of
our own logs all drive it.

Nothing inward of this package sees a MAVLink message: it gets the plain
values of companion.core.messages and companion.core.telemetry.
"""
