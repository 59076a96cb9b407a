"""The one in-memory recording type that every reader returns.

Samples are float64 arrays in SI units after conversion (acceleration in m/s^2, force in N); a channel whose
unit could not be converted keeps its original unit string (e.g. "V" without a sensitivity).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from datetime import datetime

import numpy as np

ACCELERATION_UNIT = "m/s^2"


@dataclass(frozen=True)
class Channel:
    """One sampled channel.

    name : channel name as written in the source file
    unit : unit of `samples` ("m/s^2" for acceleration after conversion)
    samples : 1-D ndarray [unit]
    axis : "x", "y", "z" when known, else None
    properties : source-file metadata of this channel (strings)
    """

    name: str
    unit: str
    samples: np.ndarray
    axis: str | None = None
    properties: Mapping[str, str] = field(default_factory=dict)


@dataclass(frozen=True)
class Recording:
    """Channels of equal length sampled at one exact rate.

    sample_rate_hz : exact sample rate [Hz] (NI 9234 rates are 51200/n: never rounded)
    start_time : UTC start of the first sample, when the file states it
    source_format : "csv", "lvm" or "tdms"
    metadata : file-level header fields (strings)
    notes : human-readable remarks of the reader (unit not recognised, channels excluded, rate snapped, ...)
    """

    channels: tuple[Channel, ...]
    sample_rate_hz: float
    source_format: str
    start_time: datetime | None = None
    metadata: Mapping[str, str] = field(default_factory=dict)
    notes: tuple[str, ...] = ()

    @property
    def n_samples(self) -> int:
        """Samples per channel."""
        return int(self.channels[0].samples.shape[-1]) if self.channels else 0

    @property
    def duration_s(self) -> float:
        """Duration [s] = n_samples / sample_rate_hz."""
        return self.n_samples / self.sample_rate_hz

    @property
    def channel_names(self) -> tuple[str, ...]:
        return tuple(c.name for c in self.channels)

    def channel(self, name: str) -> Channel:
        """The channel called `name` (KeyError naming the available channels otherwise)."""
        for c in self.channels:
            if c.name == name:
                return c
        raise KeyError(f"no channel {name!r}; channels are {list(self.channel_names)}")
