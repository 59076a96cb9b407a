"""Browser-facing security of the service: response headers (CSP, nosniff, framing, referrer) and token checks.

The Content-Security-Policy forbids inline and foreign scripts: the dashboard is ES modules from `/` and
Plotly.js from `/vendor/plotly.min.js`, nothing else runs. Plotly.js needs, besides `script-src 'self'`:
inline styles (it sets `style` attributes and injects a <style> element: `style-src 'unsafe-inline'`),
`data:`/`blob:` images (mode-bar icons, PNG snapshots) and `blob:` workers (none today, harmless).
"""

from __future__ import annotations

import hmac
from typing import Any

#: Content-Security-Policy of the dashboard and the API answers.
CSP = (
    "default-src 'self'; script-src 'self'; style-src 'self' 'unsafe-inline'; img-src 'self' data: blob:; "
    "font-src 'self' data:; connect-src 'self'; worker-src 'self' blob:; object-src 'none'; base-uri 'self'; "
    "form-action 'self'; frame-ancestors 'none'"
)

SECURITY_HEADERS: tuple[tuple[bytes, bytes], ...] = (
    (b"x-content-type-options", b"nosniff"),
    (b"referrer-policy", b"same-origin"),
    (b"x-frame-options", b"DENY"),
    (b"cross-origin-opener-policy", b"same-origin"),
)


class SecurityHeadersMiddleware:
    """Adds nosniff, referrer policy, framing denial and the CSP to every HTTP response (/docs included: its
    Swagger UI init script is a file, api/docs.py).

    Pure ASGI (no BaseHTTPMiddleware), so streamed downloads stay streamed.
    """

    def __init__(self, app: Any) -> None:
        self.app = app

    async def __call__(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return

        async def send_with_headers(message: dict[str, Any]) -> None:
            if message["type"] == "http.response.start":
                headers = [h for h in message.get("headers", []) if h[0].lower() not in _OURS]
                headers.extend(SECURITY_HEADERS)
                headers.append((b"content-security-policy", CSP.encode()))
                message["headers"] = headers
            await send(message)

        await self.app(scope, receive, send_with_headers)


_OURS = frozenset({name for name, _ in SECURITY_HEADERS} | {b"content-security-policy"})


def bearer_token(authorization: str | None) -> str | None:
    """The token of an `Authorization: Bearer <token>` header value (None when absent or another scheme)."""
    scheme, _, token = (authorization or "").strip().partition(" ")
    if scheme.lower() != "bearer" or not token.strip():
        return None
    return token.strip()


def token_matches(given: str | None, expected: str) -> bool:
    """True when the header token `given` equals `expected`, compared in constant time (hmac.compare_digest).

    Starlette decodes header values as Latin-1, so `given.encode("latin-1")` gives back the bytes the client
    sent; they are compared with the UTF-8 bytes of the configured token (a non-ASCII token sent as UTF-8 by
    curl or a script matches; encoding `given` as UTF-8 instead would turn its non-ASCII bytes into mojibake
    and refuse the right token: found by tests/reliability/test_access_control.py).
    """
    want = expected.encode("utf-8")
    try:
        got = given.encode("latin-1") if given is not None else None
    except UnicodeEncodeError:  # not from a real header
        got = None
    if got is None:
        hmac.compare_digest(want, want)  # about the same work whether or not a token was sent
        return False
    return hmac.compare_digest(got, want)
