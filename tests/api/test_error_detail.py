"""Error sentences a person can act on: a body that is not JSON says so and where (not "8: JSON decode error")."""

from __future__ import annotations

from fastapi.testclient import TestClient


def test_malformed_json_body_names_the_problem_and_position(client: TestClient) -> None:
    r = client.post("/api/materials", content=b'{"name":', headers={"content-type": "application/json"})
    assert r.status_code == 422
    body = r.json()
    assert body["detail"] == "the request body is not valid JSON (JSON decode error at character 8)"
    assert body["errors"] == [{"loc": ["body", 8], "msg": "JSON decode error"}]
    assert client.get("/api/materials").json()["total"] == 3  # the seed only: nothing stored
