"""
CDR as DDS sends it (XCDR1, little endian), written value by value into a buffer.

A 4-byte encapsulation header, then each value aligned to its size from the start of the
payload, strings as a length (terminating NUL included) and the bytes, sequences as a count
and the elements. ``Publisher.publish(bytes)`` sends such a buffer as it is.
"""

from __future__ import annotations

import struct

from builtin_interfaces.msg import Time
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

_ENCAPSULATION = b'\x00\x01\x00\x00'
"""CDR, little endian."""
_HEADER = len(_ENCAPSULATION)
_PADDING = tuple(bytes(n) for n in range(8))
"""Zero bytes to pad with, by count."""


class CdrWriter:
    """Append CDR values to a buffer."""

    def __init__(self) -> None:
        self._buffer = bytearray(_ENCAPSULATION)

    def _align(self, size: int) -> None:
        self._buffer += _PADDING[-(len(self._buffer) - _HEADER) % size]

    def byte(self, value: bytes) -> None:
        """
        Append one octet (a uint8 or a char).

        :param value: the octet, as one-element bytes.
        """
        self._buffer += value

    def uint32(self, value: int) -> None:
        """
        Append an unsigned 32-bit integer.

        :param value: the value.
        """
        self._align(4)
        self._buffer += struct.pack('<I', value)

    def time(self, seconds: int, nanoseconds: int) -> None:
        """
        Append a builtin_interfaces Time or Duration.

        :param seconds: int32 seconds.
        :param nanoseconds: uint32 nanoseconds.
        """
        self._align(4)
        self._buffer += struct.pack('<iI', seconds, nanoseconds)

    def string(self, text: str) -> None:
        """
        Append a string.

        :param text: the string.
        """
        data = text.encode()
        buffer = self._buffer
        # Inlined: diagnostics write some 50 strings a cycle.
        buffer += _PADDING[-(len(buffer) - _HEADER) % 4]
        buffer += struct.pack('<I', len(data) + 1)
        buffer += data
        buffer += b'\x00'

    def header(self, stamp: Time, frame: str) -> None:
        """
        Append a std_msgs Header.

        :param stamp: its time.
        :param frame: its frame id.
        """
        self.time(stamp.sec, stamp.nanosec)
        self.string(frame)

    def strings(self, texts: tuple[str, ...] | list[str]) -> None:
        """
        Append a sequence of strings.

        :param texts: the strings.
        """
        self.uint32(len(texts))
        for text in texts:
            self.string(text)

    def doubles(self, values: FloatArray) -> None:
        """
        Append 64-bit floats: one or more nested messages made of doubles only.

        :param values: the values, in field order.
        """
        if values.size:   # CDR aligns a value where one is written: none, no padding
            self._align(8)
            self._buffer += values.tobytes()

    def append(self, data: bytes) -> None:
        """
        Append bytes laid out by the caller (aligned as CDR asks from here).

        :param data: the bytes.
        """
        if data:
            self._align(8)
            self._buffer += data

    def append_unaligned(self, data: bytes) -> None:
        """
        Append bytes written by another writer from the same payload offset modulo 8.

        :param data: the bytes (their own padding included).
        """
        self._buffer += data

    def serialized(self) -> bytes:
        """Return the serialised message."""
        return bytes(self._buffer)
