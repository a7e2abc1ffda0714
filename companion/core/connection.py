"""Connection strings: the one parser, shared by `companion run --mavlink`,
`--detector`, the config's `link.autopilot` / `link.detectors`, `companion
demo` and `sim --endpoint`.

`parse_connection(text)` checks the form before anything is opened and
returns a `Connection`; every problem is a LinkError naming the string and
saying what is wrong (and, for an unknown form, which forms are accepted).
Pure (in the core so that config validation can use it): no sockets, no
pymavlink; companion.mavlink.link opens what this parses, and checks there
that the host resolves and a port to listen on is free.

Accepted (pymavlink's forms, the ones the companion supports):

  udpin:HOST:PORT     listen on HOST:PORT (0.0.0.0: every interface)
  udp:HOST:PORT       the same as udpin
  udpout:HOST:PORT    send to HOST:PORT, read the replies
  tcp:HOST:PORT       connect to a TCP server
  tcpin:HOST:PORT     listen for one TCP client
  DEVICE[,BAUD]       a serial device (/dev/ttyAMA0,921600 or COM3,57600;
                      default 115200 baud)
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from companion.core.errors import LinkError

NETWORK_SCHEMES = ("udpin", "udpout", "tcp", "tcpin")
ALIASES = {"udp": "udpin"}
ACCEPTED_FORMS = ("udpin:HOST:PORT, udp:HOST:PORT, udpout:HOST:PORT, tcp:HOST:PORT, tcpin:HOST:PORT, "
                  "or a serial device DEVICE[,BAUD] (e.g. /dev/ttyAMA0,921600 or COM3,57600)")
DEFAULT_BAUD = 115200
_WINDOWS_PORT = re.compile(r"COM\d+", re.IGNORECASE)


@dataclass(frozen=True)
class Connection:
    """A parsed connection string. `scheme` is udpin, udpout, tcp, tcpin or
    serial (`udp` is read as udpin); network links have `host` and `port`,
    serial ones `device` and `baud`."""
    text: str
    scheme: str
    host: str = ""
    port: int = 0
    device: str = ""
    baud: int = DEFAULT_BAUD

    @property
    def endpoint(self) -> str:
        """HOST:PORT, or the serial device."""
        return f"{self.host}:{self.port}" if self.scheme != "serial" else self.device

    @property
    def listens(self) -> bool:
        return self.scheme in ("udpin", "tcpin")

    @property
    def is_stream(self) -> bool:
        return self.scheme in ("tcp", "tcpin")

    @property
    def pymavlink_device(self) -> str:
        """What pymavlink's mavlink_connection() takes (with `baud` for serial)."""
        return f"{self.scheme}:{self.host}:{self.port}" if self.scheme != "serial" else self.device


def parse_connection(text: str) -> Connection:
    """`text` -> Connection; LinkError(text, why) when it is empty, of an
    unknown form, or has a bad host, port or baud rate."""
    if not isinstance(text, str) or not text.strip():
        raise LinkError(str(text), f"empty connection string; expected {ACCEPTED_FORMS}")
    if text != text.strip():
        raise LinkError(text, "leading or trailing white space")
    scheme, sep, rest = text.partition(":")
    scheme = ALIASES.get(scheme.lower(), scheme.lower()) if sep else ""
    if scheme in NETWORK_SCHEMES:
        return _network(text, scheme, rest)
    if text.startswith("/") or _WINDOWS_PORT.fullmatch(text.partition(",")[0]):
        return _serial(text)
    what = f"unknown scheme {text.partition(':')[0]!r}" if sep else "neither a known scheme nor a serial device"
    raise LinkError(text, f"{what}; expected {ACCEPTED_FORMS}")


def _network(text: str, scheme: str, rest: str) -> Connection:
    host, sep, port_text = rest.rpartition(":")
    if not sep:
        raise LinkError(text, f"expected {scheme}:HOST:PORT (no port given)")
    if not host.strip():
        raise LinkError(text, f"expected {scheme}:HOST:PORT (no host given; 0.0.0.0 listens on every interface)")
    if not port_text.isdigit():
        raise LinkError(text, f"port {port_text!r} is not a number; the port must be 1-65535")
    port = int(port_text)
    if not 1 <= port <= 65535:
        raise LinkError(text, f"port {port} is out of range; the port must be 1-65535")
    return Connection(text, scheme, host=host, port=port)


def _serial(text: str) -> Connection:
    device, sep, baud_text = text.partition(",")
    if not sep:
        return Connection(text, "serial", device=device)
    if not baud_text.isdigit() or int(baud_text) <= 0:
        raise LinkError(text, f"baud rate {baud_text!r} is not a positive whole number (e.g. {DEFAULT_BAUD})")
    return Connection(text, "serial", device=device, baud=int(baud_text))
