"""The in-memory pipe: a working transport, not a mock."""

from companion.mavlink.transport import MemoryPipe


def test_what_the_peer_puts_is_received_once_in_order_and_empty_puts_are_nothing():
    pipe = MemoryPipe()
    pipe.put(b"one")
    pipe.put(b"")
    pipe.put(bytearray(b"two"))
    assert pipe.receive() == [b"one", b"two"]
    assert pipe.receive() == []


def test_what_the_driver_sends_is_taken_once_or_handed_straight_to_on_send():
    pipe = MemoryPipe()
    assert pipe.send(b"a") and pipe.send(b"b")
    assert pipe.take() == [b"a", b"b"] and pipe.take() == []

    forwarded = []
    pipe = MemoryPipe(on_send=forwarded.append)
    pipe.send(b"c")
    assert forwarded == [b"c"] and pipe.take() == []


def test_wait_never_sleeps_it_only_calls_on_wait_and_a_closed_pipe_sends_nothing():
    waited = []
    pipe = MemoryPipe(on_wait=waited.append)
    pipe.wait(0.25)
    MemoryPipe().wait(3600.0)                        # no on_wait: returns at once
    assert waited == [0.25]
    pipe.close()
    pipe.wait(1.0)
    assert waited == [0.25] and pipe.send(b"x") is False and pipe.closed
