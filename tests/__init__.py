"""The test suite: one package per package of companion/ and sim/, plus real-UDP runs (udp/)."""
