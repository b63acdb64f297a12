"""One redaction step that every writer passes: no API key in any output.

An API key can reach text that parkmind writes in many ways: a server that echoes the bearer
token into its reply (rationales, raw responses, feedback, evidence), an error message that
quotes a URL or a header, a traceback. Instead of scrubbing at each source, every writer passes
its text or JSON object through :func:`redact` (or :func:`redact_text`): result files
(``io.results``), bench records and reports, transcripts, web run files and events, evolve logs,
the CLI's lines and error texts (``errors.error_text``).

Secrets are what the LLM clients registered (:func:`register_secret`, called with every API key
they are given) plus the values of the key variables of the environment (:data:`KEY_VARIABLES`)
at the time of writing. Each is replaced by :data:`REDACTED`, also in its JSON-escaped form.
Strings shorter than :data:`MIN_SECRET_CHARS` are not searched for (placeholders such as
``"EMPTY"`` would redact ordinary words).

Replay: a transcript holds the redacted text, so the replay key of a request is the hash of its
*redacted* canonical form (:func:`parkmind.decision.llm.transcript.request_hash`): recording and
replay hash the same text whether or not a secret was in it.
"""

from __future__ import annotations

import json
import os
import threading
from typing import Any, Iterable

REDACTED = "[redacted]"
MIN_SECRET_CHARS = 8  # [-] shorter "secrets" (placeholders) are not searched for
KEY_VARIABLES = ("PARKMIND_API_KEY", "OPENAI_API_KEY")  # environment variables that hold API keys

_SECRETS: set[str] = set()
_LOCK = threading.Lock()


def register_secret(secret: str | None) -> None:
    """Redact ``secret`` from every output of this process from now on (ignored when shorter
    than :data:`MIN_SECRET_CHARS` or not a string)."""
    if isinstance(secret, str) and len(secret) >= MIN_SECRET_CHARS:
        with _LOCK:
            _SECRETS.add(secret)


def secrets() -> tuple[str, ...]:
    """The secrets redacted now: the registered ones and the key variables' values, longest first."""
    found = set(_SECRETS)
    for name in KEY_VARIABLES:
        value = os.environ.get(name)
        if value and len(value) >= MIN_SECRET_CHARS:
            found.add(value)
    return tuple(sorted(found, key=len, reverse=True))


def _forms(secret: str) -> Iterable[str]:
    yield secret
    escaped = json.dumps(secret)[1:-1]
    if escaped != secret:
        yield escaped
    ascii_escaped = json.dumps(secret, ensure_ascii=True)[1:-1]
    if ascii_escaped not in (secret, escaped):
        yield ascii_escaped


def redact_text(text: str, extra: Iterable[str] = ()) -> str:
    """``text`` with every secret (and ``extra``) replaced by :data:`REDACTED`."""
    if not isinstance(text, str) or not text:
        return text
    for secret in (*secrets(), *(s for s in extra if isinstance(s, str) and len(s) >= MIN_SECRET_CHARS)):
        for form in _forms(secret):
            if form in text:
                text = text.replace(form, REDACTED)
    return text


def redact(value: Any, extra: Iterable[str] = ()) -> Any:
    """A copy of a JSON-like ``value`` (dicts, lists, tuples, strings, numbers) with every string
    (keys included) passed through :func:`redact_text`; other objects are returned as they are."""
    extra = tuple(extra)
    if not secrets() and not extra:
        return value
    return _walk(value, extra)


def _walk(value: Any, extra: tuple) -> Any:
    if isinstance(value, str):
        return redact_text(value, extra)
    if isinstance(value, dict):
        return {_walk(k, extra): _walk(v, extra) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return type(value)(_walk(v, extra) for v in value) if isinstance(value, list) else tuple(
            _walk(v, extra) for v in value)
    return value
