"""API schemas (pydantic), one module per resource: `XxxCreate` (POST body), `XxxUpdate` (PATCH body, every
field optional, only the fields sent are changed), `XxxPublic` (responses). Separate from the ORM tables."""
