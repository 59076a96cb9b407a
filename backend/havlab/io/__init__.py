"""havlab.io: recording readers (CSV, NI LabVIEW LVM, NI TDMS) returning one `Recording` in SI units.

Public API
- `read_recording(path, *, fmt=None, sample_rate_hz=None, sensitivity_mv_per_g=None,
  sensitivity_mv_per_m_per_s2=None, remove_dc=False, resample=False, group=None, name=None,
  unitless_as=None) -> Recording`
- `detect_format(path) -> "csv" | "lvm" | "tdms"` (from content)
- `read_csv` / `parse_csv`, `read_lvm` / `parse_lvm`, `read_tdms`
- `RecordingError(ValueError)` with `file`, `line`, `channel`
- `Recording`, `Channel`, units helpers in `havlab.io.units`
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from havlab.io.csv import parse_csv, read_csv
from havlab.io.detect import detect_format
from havlab.io.errors import RecordingError
from havlab.io.lvm import parse_lvm, read_lvm
from havlab.io.recording import ACCELERATION_UNIT, Channel, Recording
from havlab.io.tdms import read_tdms
from havlab.io.units import (
    STANDARD_GRAVITY_M_PER_S2,
    UNITLESS_AS,
    check_unitless_as,
    remove_dc_offsets,
    take_unitless_as,
)

FORMATS = ("csv", "lvm", "tdms")

__all__ = [
    "ACCELERATION_UNIT", "FORMATS", "STANDARD_GRAVITY_M_PER_S2", "UNITLESS_AS", "Channel", "Recording",
    "RecordingError", "detect_format", "parse_csv", "parse_lvm", "read_csv", "read_lvm", "read_recording", "read_tdms",
]


def read_recording(path: str | Path, *, fmt: str | None = None, sample_rate_hz: float | None = None,
                   sensitivity_mv_per_g: float | None = None, sensitivity_mv_per_m_per_s2: float | None = None,
                   remove_dc: bool = False, resample: bool = False, group: str | None = None,
                   name: str | None = None, unitless_as: str | None = None) -> Recording:
    """Read a CSV, LVM or TDMS recording into a `Recording` (acceleration in m/s^2, exact sample rate in Hz).

    fmt : "csv", "lvm" or "tdms"; detected from the content when None.
    sample_rate_hz : user-given rate [Hz]; needed for CSV without a time column, overrides the file otherwise.
    sensitivity_mv_per_g / sensitivity_mv_per_m_per_s2 : converts V/mV channels to m/s^2 (give one).
    remove_dc : subtract the mean of every acceleration channel.
    resample : CSV only; interpolate an irregular time column onto a uniform grid (see `parse_csv`).
    group : TDMS only; the group to read (default: the first group with waveform data).
    name : the file name to use in error messages and metadata (e.g. an upload's original name).
    unitless_as : "m/s^2" or "g": the unit of channels whose file states none (e.g. a CSV header `x y z`); they
        become m/s^2 (g x 9.80665), each with a note, before any DC removal. None leaves them unit "".
    """
    p = Path(path)
    shown = name or str(p)
    if fmt is None:
        try:
            fmt = detect_format(p)
        except RecordingError as exc:
            raise RecordingError(exc.reason, file=shown, line=exc.line, channel=exc.channel) from None
    fmt = fmt.lower()
    unitless_as = check_unitless_as(unitless_as, file=shown)
    # With unitless_as the readers leave DC alone: it is removed below, once the unit-less channels are m/s^2.
    common = {"sample_rate_hz": sample_rate_hz, "sensitivity_mv_per_g": sensitivity_mv_per_g,
              "sensitivity_mv_per_m_per_s2": sensitivity_mv_per_m_per_s2,
              "remove_dc": remove_dc and unitless_as is None, "name": shown}
    if fmt != "csv" and resample:
        raise RecordingError("resample applies to CSV time columns only", file=shown)
    if fmt != "tdms" and group is not None:
        raise RecordingError("group applies to TDMS files only", file=shown)
    if fmt == "csv":
        rec = read_csv(p, resample=resample, **common)
    elif fmt == "lvm":
        rec = read_lvm(p, **common)
    elif fmt == "tdms":
        rec = read_tdms(p, group=group, **common)
    else:
        raise RecordingError(f"unknown format {fmt!r}; use one of {', '.join(FORMATS)}", file=shown)
    if unitless_as is None:
        return rec
    channels, notes = take_unitless_as(rec.channels, unitless_as)
    if remove_dc:
        channels, dc_notes = remove_dc_offsets(channels)
        notes += dc_notes
    return replace(rec, channels=channels, notes=(*rec.notes, *notes))
