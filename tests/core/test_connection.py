"""Connection strings: one parser for every link the companion and the SITL
open. Each form it accepts, and every malformed string refused with the
string named and what is wrong."""

import pytest

from companion.core.connection import ACCEPTED_FORMS, Connection, parse_connection
from companion.core.errors import LinkError


@pytest.mark.parametrize("text, expected", [
    ("udpin:0.0.0.0:14540", Connection("udpin:0.0.0.0:14540", "udpin", host="0.0.0.0", port=14540)),
    ("udp:127.0.0.1:14550", Connection("udp:127.0.0.1:14550", "udpin", host="127.0.0.1", port=14550)),
    ("udpout:10.0.0.2:14580", Connection("udpout:10.0.0.2:14580", "udpout", host="10.0.0.2", port=14580)),
    ("tcp:localhost:5760", Connection("tcp:localhost:5760", "tcp", host="localhost", port=5760)),
    ("tcpin:0.0.0.0:5762", Connection("tcpin:0.0.0.0:5762", "tcpin", host="0.0.0.0", port=5762)),
    ("udpin:127.0.0.1:1", Connection("udpin:127.0.0.1:1", "udpin", host="127.0.0.1", port=1)),
    ("udpin:127.0.0.1:65535", Connection("udpin:127.0.0.1:65535", "udpin", host="127.0.0.1", port=65535)),
    ("/dev/ttyAMA0,921600", Connection("/dev/ttyAMA0,921600", "serial", device="/dev/ttyAMA0", baud=921600)),
    ("/dev/ttyUSB0", Connection("/dev/ttyUSB0", "serial", device="/dev/ttyUSB0", baud=115200)),
    ("COM3,57600", Connection("COM3,57600", "serial", device="COM3", baud=57600)),
])
def test_every_accepted_form_parses(text, expected):
    assert parse_connection(text) == expected


@pytest.mark.parametrize("text, words", [
    ("udpin:127.0.0.1:99999", "port 99999 is out of range; the port must be 1-65535"),
    ("udpin:127.0.0.1:0", "port 0 is out of range; the port must be 1-65535"),
    ("udpout:127.0.0.1:port", "port 'port' is not a number; the port must be 1-65535"),
    ("udpin:127.0.0.1:-1", "is not a number; the port must be 1-65535"),
    ("udpin:127.0.0.1", "no port given"),
    ("udpout::14540", "no host given"),
    ("foo:bar", "unknown scheme 'foo'"),
    ("localhost", "neither a known scheme nor a serial device"),
    ("/dev/ttyAMA0,fast", "baud rate 'fast' is not a positive whole number"),
    (" udpin:0.0.0.0:14540", "white space"),
])
def test_a_malformed_string_is_refused_naming_it_and_why(text, words):
    with pytest.raises(LinkError) as err:
        parse_connection(text)
    assert err.value.connection == text and words in err.value.why
    assert str(err.value).startswith(f"{text}: ") and words in str(err.value)


def test_an_unknown_scheme_lists_every_accepted_form():
    with pytest.raises(LinkError) as err:
        parse_connection("foo:bar")
    assert ACCEPTED_FORMS in err.value.why
    for form in ("udpin:HOST:PORT", "udpout:HOST:PORT", "tcp:HOST:PORT", "tcpin:HOST:PORT", "DEVICE[,BAUD]"):
        assert form in ACCEPTED_FORMS


@pytest.mark.parametrize("text", ["", "   "])
def test_an_empty_string_is_refused_not_taken_for_a_default(text):
    with pytest.raises(LinkError, match="empty connection string") as err:
        parse_connection(text)
    assert str(err.value).startswith(repr(text))


def test_the_error_is_a_value_error_too():
    """sim and older callers catch ValueError."""
    with pytest.raises(ValueError):
        parse_connection("foo:bar")
