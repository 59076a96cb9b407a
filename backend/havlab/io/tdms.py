"""NI TDMS files through nptdms: `read_tdms(path)`.

One group forms the recording: the `group` asked for, else the first group with waveform data (channels with
samples). Its non-empty channels must share one rate (`wf_increment`, snapped to 51200/n within double
rounding) or the file is refused. DAQmx raw data are scaled by nptdms (NI_Scale properties). Units from
`unit_string`, else `NI_UnitDescription`. `wf_start_time` -> `Recording.start_time` (UTC).

Memory: the file is opened in streaming mode (`TdmsFile.open`) and read in one pass over its data chunks, each
chunk written straight into its channel's preallocated float64 array: the file's data never sit in memory
twice (only one chunk's raw values at a time), and other groups are never loaded.
"""

from __future__ import annotations

import logging
import struct
import warnings
from datetime import UTC, datetime, timedelta
from pathlib import Path

import numpy as np
from nptdms import TdmsFile

from havlab.io.errors import RecordingError, read_head
from havlab.io.recording import Recording
from havlab.io.timebase import snap_rate
from havlab.io.units import RawChannel, all_finite, to_si

_LEAD_IN_BYTES = 28


class _Capture(logging.Handler):
    """Collects nptdms log warnings (it reports truncated segments through logging, not exceptions)."""

    def __init__(self) -> None:
        super().__init__(logging.WARNING)
        self.messages: list[str] = []

    def emit(self, record: logging.LogRecord) -> None:
        self.messages.append(record.getMessage())


_RATE_REL_TOL = 1e-9  # wf_increment is a double of 1/rate: snap within double-rounding only


def _prop_str(value: object) -> str:
    if isinstance(value, np.datetime64):
        return str(value.astype("datetime64[us]")) + "Z"
    return str(value)


def _start(value: object) -> datetime | None:
    if isinstance(value, np.datetime64):
        us = value.astype("datetime64[us]").astype(np.int64)
        return datetime(1970, 1, 1, tzinfo=UTC) + timedelta(microseconds=int(us))
    return None


def read_tdms(path: str | Path, *, group: str | None = None, sample_rate_hz: float | None = None,
              sensitivity_mv_per_g: float | None = None, sensitivity_mv_per_m_per_s2: float | None = None,
              remove_dc: bool = False, name: str | None = None) -> Recording:
    """Read one group of a TDMS file into a `Recording` (samples in SI, exact rate [Hz]).

    Metadata keys: file properties as "file.<key>", group properties "group.<key>", "group", "groups"
    (all group names, "|"-joined), and "other_group.<name>" summaries (e.g. a static value channel).
    """
    p = Path(path)
    shown = name or str(p)
    magic = read_head(p, 4, shown)
    if magic != b"TDSm":
        raise RecordingError("not a TDMS file (it does not start with 'TDSm')", file=shown)
    if p.stat().st_size < _LEAD_IN_BYTES:
        raise RecordingError(f"the TDMS file is truncated ({p.stat().st_size} bytes, shorter than one segment "
                             "lead-in)", file=shown)
    notes: list[str] = []
    logged = _Capture()
    log = logging.getLogger("nptdms")
    log.addHandler(logged)
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            with TdmsFile.open(p) as tdms:
                rec = _read_group(tdms, group, shown, sample_rate_hz, notes)
    except RecordingError:
        raise
    except (ValueError, KeyError, EOFError, struct.error, OSError, IndexError) as exc:
        raise RecordingError(f"the TDMS file is damaged or truncated ({type(exc).__name__}: {exc})",
                             file=shown) from None
    finally:
        log.removeHandler(logged)
    if any("less data than expected" in m for m in logged.messages):
        raise RecordingError("the TDMS file is truncated: its last segment holds less data than its header "
                             "announces", file=shown)
    if any("metadata is incomplete" in m for m in logged.messages):
        raise RecordingError("the TDMS file is truncated: the metadata of its last segment is incomplete",
                             file=shown)
    notes += [f"nptdms: {m}" for m in logged.messages]
    notes += [f"nptdms: {w.message}" for w in caught]
    raw, rate, start, meta = rec
    channels, unit_notes = to_si(raw, file=shown, sensitivity_mv_per_g=sensitivity_mv_per_g,
                                 sensitivity_mv_per_m_per_s2=sensitivity_mv_per_m_per_s2, remove_dc=remove_dc)
    return Recording(channels=channels, sample_rate_hz=rate, source_format="tdms", start_time=start,
                     metadata=meta, notes=(*notes, *unit_notes))


def _read_group(tdms: TdmsFile, group: str | None, shown: str, sample_rate_hz: float | None, notes: list[str]
                ) -> tuple[list[RawChannel], float, datetime | None, dict[str, str]]:
    groups = tdms.groups()
    names = [g.name for g in groups]
    if group is not None:
        if group not in names:
            raise RecordingError(f"no group {group!r}; groups are {names}", file=shown)
        chosen = tdms[group]
    else:
        with_data = [g for g in groups if any(len(c) > 0 for c in g.channels())]
        if not names:
            raise RecordingError("the TDMS file holds no groups (empty or truncated)", file=shown)
        if not with_data:
            raise RecordingError(f"no group holds samples (groups: {names})", file=shown)
        chosen = with_data[0]
    meta = {f"file.{k}": _prop_str(v) for k, v in tdms.properties.items()}
    meta.update({f"group.{k}": _prop_str(v) for k, v in chosen.properties.items()})
    meta["group"] = chosen.name
    meta["groups"] = "|".join(names)
    for g in groups:
        if g.name != chosen.name:
            for c in g.channels():
                props = ", ".join(f"{k}={_prop_str(v)}" for k, v in c.properties.items()
                                  if k in {"unit_string", "Value", "wf_increment"})
                meta[f"other_group.{g.name}/{c.name}"] = f"{len(c)} samples" + (f"; {props}" if props else "")
    chans = []
    for c in chosen.channels():
        kind = np.dtype(c.dtype).kind if c.dtype is not None else "?"
        if len(c) > 0 and kind not in "iufb":
            notes.append(f"channel {c.name!r} holds {np.dtype(c.dtype)} values, not numbers, and was left out")
        elif len(c) > 0:
            chans.append(c)
    if not chans:
        raise RecordingError(f"group {chosen.name!r} holds no samples", file=shown)
    for c in chosen.channels():
        if len(c) == 0:
            notes.append(f"channel {c.name!r} of group {chosen.name!r} holds no samples and was left out")
    rates: dict[str, float | None] = {}
    for c in chans:
        inc = c.properties.get("wf_increment")
        rates[c.name] = None if inc is None or float(inc) <= 0 else 1.0 / float(inc)
    if sample_rate_hz is not None:
        rate = float(sample_rate_hz)
        notes.append(f"sample rate {rate:.10g} Hz given by the user; wf_increment ignored")
    else:
        missing = [n for n, r in rates.items() if r is None]
        if missing:
            raise RecordingError(f"no wf_increment (sample interval) for channel(s) {missing}; give sample_rate_hz",
                                 file=shown, channel=missing[0])
        distinct = sorted({snap_rate(r, _RATE_REL_TOL)[0] for r in rates.values() if r is not None})
        if len(distinct) > 1:
            listing = ", ".join(f"{n!r} {snap_rate(r, _RATE_REL_TOL)[0]:.10g} Hz" for n, r in rates.items() if r)
            raise RecordingError(f"group {chosen.name!r} holds channels at different sample rates ({listing}); "
                                 "a recording has one rate", file=shown, channel=chans[-1].name)
        rate = distinct[0]
    lengths = {c.name: len(c) for c in chans}
    n = min(lengths.values())
    if len(set(lengths.values())) > 1:
        notes.append(f"channels of group {chosen.name!r} differ in length ({lengths}); all cut to {n} samples")
    # one pass over the file's data chunks, each written straight into its channel's float64 array
    out = {c.name: np.empty(len(c), dtype=np.float64) for c in chans}
    filled = dict.fromkeys(out, 0)
    for chunk in tdms.data_chunks():
        if chosen.name not in {g.name for g in chunk.groups()}:
            continue
        gchunk = chunk[chosen.name]
        present = {c.name for c in gchunk.channels()}
        for cname, arr in out.items():
            if cname not in present:
                continue
            part = gchunk[cname][:]
            k = filled[cname]
            m = min(part.size, arr.size - k)
            arr[k:k + m] = part[:m]
            filled[cname] = k + m
    raw: list[RawChannel] = []
    start: datetime | None = None
    for c in chans:
        samples = out[c.name][:n]
        if filled[c.name] < n:
            raise RecordingError(f"the channel holds {filled[c.name]} samples, its metadata announce {len(c)}",
                                 file=shown, channel=c.name)
        if not all_finite(samples):
            i = int(np.flatnonzero(~np.isfinite(samples))[0])
            raise RecordingError(f"sample {i} is not a finite number", file=shown, channel=c.name)
        unit = str(c.properties.get("unit_string") or c.properties.get("NI_UnitDescription") or "")
        props = {k: _prop_str(v) for k, v in c.properties.items() if not k.startswith("NI_Scale[")}
        raw.append(RawChannel(c.name, unit, samples, props))
        if start is None:
            start = _start(c.properties.get("wf_start_time"))
    return raw, rate, start, meta
