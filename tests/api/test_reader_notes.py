"""Recording.notes of the reader (havlab.io) are stored with the upload and shown as `reader_notes`."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from fastapi.testclient import TestClient

from havlab.io import read_recording


def test_reader_notes_stored_and_returned(client: TestClient, tmp_path: Path) -> None:
    body = "time [s],x [V],y [m/s^2]\n" + "".join(f"{i / 1000},{0.1 * (i % 7)},{0.2 * (i % 5)}\n" for i in range(64))
    path = tmp_path / "volts.csv"
    path.write_text(body)
    expected = list(read_recording(path).notes)  # independent of the service: the reader itself
    assert expected and "is in V" in expected[0]
    r = client.post("/api/recordings", files={"file": ("volts.csv", body.encode(), "text/csv")})
    assert r.status_code == 201, r.text
    rec = r.json()
    assert rec["reader_notes"] == expected
    assert client.get(f"/api/recordings/{rec['id']}").json()["reader_notes"] == expected
    listed = client.get("/api/recordings").json()["items"]
    assert [x["reader_notes"] for x in listed if x["id"] == rec["id"]] == [expected]


def test_reader_notes_empty_for_a_clean_file(upload_csv: Any) -> None:
    rec = upload_csv(name="clean")
    assert rec["reader_notes"] == []
