"""Units of recorded channels: parsing from column names and conversion to SI (acceleration in m/s^2).

Conversions: 1 g = 9.80665 m/s^2 (standard gravity, ISO 80000-3 / CGPM 1901); a voltage channel becomes
acceleration through the sensor sensitivity, a [m/s^2] = u [mV] / S [mV/(m/s^2)] = u [mV] * g / S [mV/g].
A unit that is not recognised stays as written and is reported in the recording's notes.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field, replace

import numpy as np

from havlab.io.errors import RecordingError
from havlab.io.recording import ACCELERATION_UNIT, Channel

STANDARD_GRAVITY_M_PER_S2 = 9.80665

# canonical unit -> spellings seen in CSV headers, LVM Y_Unit_Label, TDMS unit_string / NI_UnitDescription
_SPELLINGS: dict[str, tuple[str, ...]] = {
    "m/s^2": ("m/s^2", "m/s2", "m/s²", "m/s**2", "m s^-2", "m s-2", "m*s^-2", "ms^-2", "ms-2", "m/sec^2",
              "m/sec2", "m/s/s", "mps2", "meters/second^2", "metres/second^2", "m/(s^2)"),
    "g": ("g", "gn", "g0", "g-force", "gee"),
    "V": ("v", "volt", "volts"),
    "mV": ("mv", "millivolt", "millivolts"),
    "N": ("n", "newton", "newtons"),
    "m/s": ("m/s", "mps", "m s^-1"),
    "m": ("m", "meter", "meters", "metre", "metres"),
    "mm": ("mm",),
    "s": ("s", "sec", "second", "seconds"),
    "ms": ("ms", "msec", "millisecond", "milliseconds"),
    "us": ("us", "µs", "μs", "microsecond", "microseconds"),
    "Hz": ("hz",),
    "deg": ("deg", "°", "degree", "degrees"),
    "degF": ("°f", "degf", "deg f"),
    "degC": ("°c", "degc", "deg c"),
    "Pa": ("pa", "pascal", "pascals"),
}
_LOOKUP = {s.lower(): canon for canon, spellings in _SPELLINGS.items() for s in spellings}
ACCELERATION_UNITS = frozenset({"m/s^2", "g"})
#: accepted values of `unitless_as` (unit assumed for channels whose file states none)
UNITLESS_AS = ("m/s^2", "g")
VOLTAGE_UNITS = frozenset({"V", "mV"})
_MV_PER_UNIT = {"V": 1000.0, "mV": 1.0}

_NAME_UNIT = re.compile(r"^(?P<name>.*?)\s*(?:\[(?P<u1>[^\[\]]*)\]|\((?P<u2>[^()]*)\))\s*$")
_AXIS = re.compile(r"^(?:(?P<pre>[a-z]*?)[\s_\-.:]*)?(?P<axis>[xyz])$")
_AXIS_PREFIXES = frozenset({"", "a", "acc", "accel", "acceleration", "gf", "g", "f", "ch", "axis", "accx"})


def normalize_unit(unit: str | None) -> str | None:
    """Canonical spelling of a unit ("m/s2" -> "m/s^2", "Volts" -> "V"), or None when not recognised."""
    if unit is None:
        return None
    key = re.sub(r"\s+", " ", unit.strip()).lower()
    return _LOOKUP.get(key) or _LOOKUP.get(key.replace(" ", ""))


def split_name_unit(header: str) -> tuple[str, str]:
    """Split a column header "ax [m/s^2]" / "Y (g)" / "Voltage_0 (V)" into (name, unit as written).

    A header without a bracketed suffix gives unit "". A bracket that is not a unit but a label, such as
    "Excitation (Trigger)", is split all the same; the unknown unit is reported later by `to_si`.
    """
    text = header.strip()
    m = _NAME_UNIT.match(text)
    if not m or not m.group("name"):
        return text, ""
    unit = m.group("u1") if m.group("u1") is not None else m.group("u2")
    return m.group("name").strip(), unit.strip()


def infer_axis(name: str) -> str | None:
    """"x"/"y"/"z" from names such as "x", "ax", "accel_x", "gFx", "Acc Z"; None otherwise."""
    m = _AXIS.match(name.strip().lower())
    if m and (m.group("pre") or "") in _AXIS_PREFIXES:
        return m.group("axis")
    return None


def all_finite(a: np.ndarray) -> bool:
    """True when every sample is finite; the sum test (no temporary array) is exact unless it overflows."""
    with np.errstate(over="ignore", invalid="ignore"):
        total = float(np.sum(a))
    return bool(np.isfinite(total)) or bool(np.isfinite(a).all())


@dataclass
class RawChannel:
    """A channel as read from a file, before unit conversion (samples float64, unit as written)."""

    name: str
    unit: str
    samples: np.ndarray
    properties: dict[str, str] = field(default_factory=dict)


def check_sensitivity(sensitivity_mv_per_g: float | None, sensitivity_mv_per_m_per_s2: float | None,
                      *, file: str | None) -> float | None:
    """Sensitivity in mV/(m/s^2) from either form (None when neither is given); refuses both or <= 0."""
    if sensitivity_mv_per_g is not None and sensitivity_mv_per_m_per_s2 is not None:
        raise RecordingError("give the sensitivity either in mV/g or in mV/(m/s^2), not both", file=file)
    if sensitivity_mv_per_g is not None:
        value, unit = float(sensitivity_mv_per_g), "mV/g"
        per_si = value / STANDARD_GRAVITY_M_PER_S2
    elif sensitivity_mv_per_m_per_s2 is not None:
        value, unit = float(sensitivity_mv_per_m_per_s2), "mV/(m/s^2)"
        per_si = value
    else:
        return None
    if not np.isfinite(value) or value <= 0:
        raise RecordingError(f"the sensor sensitivity must be a positive number, not {value} {unit}", file=file)
    return per_si


def to_si(raw: list[RawChannel], *, file: str | None, sensitivity_mv_per_g: float | None = None,
          sensitivity_mv_per_m_per_s2: float | None = None, remove_dc: bool = False,
          ) -> tuple[tuple[Channel, ...], list[str]]:
    """Convert channels to SI: g -> m/s^2, V/mV -> m/s^2 with a sensitivity; optional DC removal.

    Returns the channels and human-readable notes (unknown units, voltage left unconverted, DC removed).
    `remove_dc` subtracts the mean of every acceleration channel (after conversion) [m/s^2]; see
    `remove_dc_offsets`.
    """
    sens = check_sensitivity(sensitivity_mv_per_g, sensitivity_mv_per_m_per_s2, file=file)
    notes: list[str] = []
    out: list[Channel] = []
    for rc in raw:
        props = dict(rc.properties)
        samples = np.asarray(rc.samples, dtype=np.float64)
        canon = normalize_unit(rc.unit)
        unit = canon or rc.unit.strip()
        if rc.unit.strip():
            props.setdefault("source_unit", rc.unit)
        if canon is None and rc.unit.strip():
            notes.append(f"channel {rc.name!r}: unit {rc.unit!r} is not recognised and is kept as written")
        if canon == "g":
            samples = samples * STANDARD_GRAVITY_M_PER_S2
            unit = ACCELERATION_UNIT
            props["conversion"] = f"g x {STANDARD_GRAVITY_M_PER_S2} m/s^2"
        elif canon in VOLTAGE_UNITS:
            if sens is None:
                notes.append(f"channel {rc.name!r} is in {canon}: give a sensor sensitivity (mV/g or mV/(m/s^2)) "
                             "to convert it to acceleration")
            else:
                samples = samples * (_MV_PER_UNIT[canon] / sens)
                unit = ACCELERATION_UNIT
                props["conversion"] = f"{canon} / {sens:.6g} mV/(m/s^2)"
        out.append(Channel(name=rc.name, unit=unit, samples=samples, axis=infer_axis(rc.name), properties=props))
    if sens is not None and not any(normalize_unit(rc.unit) in VOLTAGE_UNITS for rc in raw):
        notes.append("a sensor sensitivity was given but no channel is in V or mV: it was not used")
    channels = tuple(out)
    if remove_dc:
        channels, dc_notes = remove_dc_offsets(channels)
        notes += dc_notes
    return channels, notes


def remove_dc_offsets(channels: tuple[Channel, ...]) -> tuple[tuple[Channel, ...], list[str]]:
    """Subtract the mean [m/s^2] of every acceleration channel (kept in `properties['dc_removed_m_per_s2']`);
    returns the channels and one note saying what was done."""
    out = []
    for c in channels:
        if c.unit == ACCELERATION_UNIT and c.samples.size:
            mean = float(c.samples.mean())
            c = replace(c, samples=c.samples - mean, properties={**c.properties, "dc_removed_m_per_s2": repr(mean)})
        out.append(c)
    if any(c.unit == ACCELERATION_UNIT for c in out):
        return tuple(out), ["DC offset (mean) removed from the acceleration channels"]
    return tuple(out), ["DC removal asked for, but no channel is in acceleration units"]


def check_unitless_as(unitless_as: str | None, *, file: str | None) -> str | None:
    """The unit to assume for channels that state none: None, "m/s^2" or "g"; a RecordingError otherwise."""
    if unitless_as is None or unitless_as in UNITLESS_AS:
        return unitless_as
    raise RecordingError(f"unitless_as must be one of {', '.join(map(repr, UNITLESS_AS))} (the unit of channels "
                         f"whose file states none), not {unitless_as!r}", file=file)


def take_unitless_as(channels: tuple[Channel, ...], unitless_as: str) -> tuple[tuple[Channel, ...], list[str]]:
    """Channels with an empty unit taken as `unitless_as` ("m/s^2", or "g" x 9.80665 -> m/s^2), one note each.

    `properties['source_unit']` is "" (the file states none) and `properties['assumed_unit']` the unit taken.
    """
    out, notes = [], []
    for c in channels:
        if c.unit.strip():
            out.append(c)
            continue
        props = {**c.properties, "source_unit": "", "assumed_unit": unitless_as}
        samples = c.samples
        if unitless_as == "g":
            samples = samples * STANDARD_GRAVITY_M_PER_S2
            props["conversion"] = f"g x {STANDARD_GRAVITY_M_PER_S2} m/s^2"
        out.append(replace(c, unit=ACCELERATION_UNIT, samples=samples, properties=props))
        notes.append(f"channel {c.name!r} has no unit; taken as {unitless_as}")
    if not notes:
        notes.append(f"unitless_as={unitless_as!r} was given but every channel states its unit: it was not used")
    return tuple(out), notes
