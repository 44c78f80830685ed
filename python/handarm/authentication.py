"""The MAC every message of a handarm run carries (docs/plant-contract.md, "Authentication"), for a process in
Python that takes part in a run: a plant, a monitor, a tool that publishes set-points. Pure Python (hashlib's
keyed BLAKE2b), the same bytes as lib/handarm/transport/message_authentication.hpp.

    key = authentication.read_key_file("lab.key")        # 'handarm-run key lab.key', mode 0600
    signer = authentication.Signer(key)
    lc.publish(channel, signer.sign(channel, message.encode()))
    verifier = authentication.Verifier(key)
    payload = verifier.verify(channel, data)             # None: unsigned, forged, damaged or replayed
    if payload is not None: message = joint_state_t.decode(payload)

A signed message is the LCM payload, then sender (8 bytes, big-endian), counter (8 bytes, big-endian) and tag
(32 bytes) = BLAKE2b-256 keyed with the run's key over: the channel name's length (1 byte), the channel name,
the payload, the sender and the counter. A receiver takes a message only if its tag matches and its counter is
above the last one it took from that sender.
"""
import hashlib
import hmac
import os
import secrets
import stat

TRAILER_BYTES = 48
KEY_BYTES = 32


def read_key_file(path):
    """The run's 32-byte key from a key file (64 hex digits), refused as handarm-run refuses it: a file that
    other users may read or write, or one that holds anything else."""
    with open(path, "rb") as file:
        mode = os.fstat(file.fileno()).st_mode
        if not stat.S_ISREG(mode):
            raise ValueError(f"{path}: the key file is not a regular file")
        if mode & 0o077:
            raise ValueError(f"{path}: the key file may be read or written by other users "
                             f"(mode {stat.S_IMODE(mode):04o}): chmod 600 {path}")
        text = file.read(257).strip()
    try:
        key = bytes.fromhex(text.decode("ascii"))
    except (UnicodeDecodeError, ValueError):
        key = b""
    if len(text) != 2 * KEY_BYTES or len(key) != KEY_BYTES:
        raise ValueError(f"{path}: a key file holds 64 hex digits (make one with 'handarm-run key {path}')")
    return key


def tag(key, channel, payload, sender, counter):
    """The 32-byte tag of `payload` (bytes) on `channel` (str) from `sender` with `counter`."""
    name = channel.encode()
    if len(name) > 255:
        raise ValueError(f"channel {channel[:40]!r}...: longer than 255 bytes")
    data = bytes([len(name)]) + name + payload + sender.to_bytes(8, "big") + counter.to_bytes(8, "big")
    return hashlib.blake2b(data, key=key, digest_size=32).digest()


class Signer:
    """Signs the messages of one sender: a random sender number, a counter that grows by one per message."""

    def __init__(self, key):
        self._key = bytes(key)
        self.sender = secrets.randbits(64)
        self._counter = 0

    def sign(self, channel, payload):
        """`payload` followed by its trailer."""
        self._counter += 1
        return (bytes(payload) + self.sender.to_bytes(8, "big") + self._counter.to_bytes(8, "big") +
                tag(self._key, channel, bytes(payload), self.sender, self._counter))


class Verifier:
    """Checks the messages that one socket receives (each sender's in its order)."""

    def __init__(self, key):
        self._key = bytes(key)
        self._last = {}  # sender -> the last counter taken

    def verify(self, channel, data):
        """The payload if `data` is signed with the run's key for `channel` and new from its sender, else None."""
        data = bytes(data)
        if len(data) < TRAILER_BYTES:
            return None
        payload, trailer = data[:-TRAILER_BYTES], data[-TRAILER_BYTES:]
        sender = int.from_bytes(trailer[:8], "big")
        counter = int.from_bytes(trailer[8:16], "big")
        if not hmac.compare_digest(tag(self._key, channel, payload, sender, counter), trailer[16:]):
            return None
        if counter <= self._last.get(sender, 0):
            return None
        self._last[sender] = counter
        return payload
