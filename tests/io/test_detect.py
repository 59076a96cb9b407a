"""Format detection from content and the read_recording dispatcher."""

from __future__ import annotations

import bz2
from pathlib import Path

import numpy as np
import pytest
from nptdms import ChannelObject, TdmsWriter

import havlab.io
from havlab.io import RecordingError, detect_format, read_recording
from tests.io.lvm_writer import lvm_text


@pytest.fixture
def files(tmp_path: Path) -> dict[str, Path]:
    lvm = tmp_path / "a.txt"  # extension deliberately misleading: content decides
    lvm.write_text(lvm_text([{"a": np.arange(5.0)}], delta_x=0.01))
    tdms = tmp_path / "b.csv"
    with TdmsWriter(tdms) as w:
        w.write_segment([ChannelObject("G", "a", np.arange(5.0), properties={"wf_increment": 0.01})])
    csv = tmp_path / "c.lvm"
    csv.write_text("\ufefft,a\n0,1\n0.01,2\n")
    return {"lvm": lvm, "tdms": tdms, "csv": csv}


def test_detect_from_content(files: dict[str, Path]) -> None:
    for fmt, p in files.items():
        assert detect_format(p) == fmt
        rec = read_recording(p)
        assert rec.source_format == fmt and rec.sample_rate_hz == 100.0


def test_fmt_forced_and_mismatch(files: dict[str, Path]) -> None:
    with pytest.raises(RecordingError, match="not a TDMS file"):
        read_recording(files["csv"], fmt="tdms")
    with pytest.raises(RecordingError, match="this is a TDMS file, not a delimited-text table"):
        read_recording(files["tdms"], fmt="csv")
    with pytest.raises(RecordingError, match="unknown format 'xls'"):
        read_recording(files["csv"], fmt="xls")
    with pytest.raises(RecordingError, match="resample applies to CSV"):
        read_recording(files["lvm"], resample=True)


def test_binary_and_archives(tmp_path: Path) -> None:
    p = tmp_path / "x.csv"
    p.write_bytes(bz2.compress(b"t,a\n"))
    with pytest.raises(RecordingError, match="bzip2 archive"):
        detect_format(p)
    p.write_bytes(b"abc\x01\x02\x03def\n")
    with pytest.raises(RecordingError, match="binary"):
        detect_format(p)
    with pytest.raises(RecordingError, match=r"cannot open the file"):
        detect_format(tmp_path / "missing.csv")


def test_name_used_in_messages(tmp_path: Path) -> None:
    p = tmp_path / "upload-1234.tmp"
    p.write_bytes(b"")
    with pytest.raises(RecordingError, match=r"^Cannot read ride\.csv: the file is empty\.$") as e:
        read_recording(p, name="ride.csv")
    assert e.value.file == "ride.csv" and e.value.line is None and e.value.channel is None


@pytest.mark.parametrize("reader", ["read_csv", "read_lvm", "read_tdms"])
def test_readers_name_a_file_they_cannot_open(tmp_path: Path, reader: str) -> None:
    with pytest.raises(RecordingError, match=r"Cannot read ride\.dat: cannot open the file") as info:
        getattr(havlab.io, reader)(tmp_path / "missing.dat", name="ride.dat")
    assert info.value.file == "ride.dat" and info.value.line is None
