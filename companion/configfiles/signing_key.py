"""Reading the MAVLink 2 signing secret (mavlink.io message_signing) from the
file a config's `link.signing_key_file` names."""

from __future__ import annotations

import logging
import stat
from pathlib import Path

from companion.core.errors import ConfigError

log = logging.getLogger(__name__)

SIGNING_KEY_BYTES = 32      # MAVLink 2 secret key: 32 bytes (mavlink.io message_signing)
SIGNING_KEY_KEY = "link.signing_key_file"


def read_signing_key(path: str | Path, *, file: str = "<config>", key: str = SIGNING_KEY_KEY) -> bytes:
    """The 32-byte MAVLink 2 signing secret in `path`: exactly 32 raw bytes,
    or 64 hex characters (surrounding whitespace allowed). Every problem is a
    ConfigError(file, key, why) whose why names the key file; the secret
    itself never appears in a message."""
    path = Path(path)
    try:
        data = path.read_bytes()
        mode = path.stat().st_mode
    except FileNotFoundError:
        raise ConfigError(file, key, f"{path}: no such file") from None
    except OSError as exc:
        raise ConfigError(file, key, f"{path}: cannot read: {exc.strerror or exc}") from None
    if len(data) == SIGNING_KEY_BYTES:
        secret = data
    else:
        text = data.strip()
        try:
            secret = bytes.fromhex(text.decode("ascii")) if len(text) == 2 * SIGNING_KEY_BYTES else b""
        except (UnicodeDecodeError, ValueError):
            secret = b""
        if len(secret) != SIGNING_KEY_BYTES:
            raise ConfigError(file, key, f"{path}: holds {len(data)} bytes; the signing key must be "
                              f"{SIGNING_KEY_BYTES} raw bytes or {2 * SIGNING_KEY_BYTES} hex characters")
    if not any(secret):
        # PX4 and ArduPilot read an all-zero key as "signing disabled" (SETUP_SIGNING).
        raise ConfigError(file, key, f"{path}: an all-zero key means 'signing disabled' to the autopilot")
    if mode & (stat.S_IRWXG | stat.S_IRWXO):
        log.warning("signing key %s is readable by other users (chmod 600 it)", path)
    return secret
