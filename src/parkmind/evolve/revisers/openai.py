"""The ``openai`` reviser: the paper's knowledge-revision LLM behind any OpenAI-compatible
chat-completions server.

The request is built from the versioned template ``revision.v1`` (package data of
:mod:`parkmind.decision.llm`): the failure dossier in words (:func:`parkmind.evolve.dossier.as_text`),
the earlier rejected candidates for this failure with their reasons, related failures, the
current entries, the feature vocabulary and the decider's tag vocabulary. The reply must be one
JSON object, a delta (:mod:`parkmind.knowledge.delta`); it is extracted like a plan reply
(thinking blocks and code fences are tolerated) and schema-checked. A reply that is not JSON,
not a valid delta or unsafe (more than two operations, an entry without predicates, unknown
ids) is a :class:`~parkmind.evolve.revisers.base.Revision` without a delta whose ``error`` says
why; a server that fails or times out after its bounded retries likewise. Nothing raises.

The API key is resolved like the decider's (``PARKMIND_API_KEY``, then ``OPENAI_API_KEY``) and
handed only to the HTTP client; recorded calls hold the messages and the reply, scrubbed of it.
"""

from __future__ import annotations

import json

from parkmind.decision.llm.client import ChatRequest, OpenAIChatClient, RetryPolicy, safe_url
from parkmind.decision.llm.openai_decider import DEFAULT_TIMEOUT, resolve_api_key
from parkmind.decision.llm.prompts import load_template
from parkmind.decision.llm.reply import extract_json, quote, strip_thinking
from parkmind.errors import ConfigError, KnowledgeFormatError
from parkmind.evolve.dossier import as_text
from parkmind.evolve.revisers.base import KnowledgeReviser, Revision, RevisionRequest
from parkmind.knowledge.delta import check_delta, parse_delta
from parkmind.knowledge.features import FEATURES
from parkmind.redact import redact_text, register_secret

TEMPLATE = "revision.v1"
DEFAULT_TEMPERATURE = 0.2  # [-]


def _tag_table() -> str:
    from parkmind.decision.geometric import knowledge as tags

    lines = [line.rstrip() for line in (tags.__doc__ or "").splitlines()]
    start = next((i for i, line in enumerate(lines) if line.startswith("=====")), None)
    if start is None:
        return "(none)"
    end = max(i for i, line in enumerate(lines) if line.startswith("====="))
    return "\n".join(lines[start:end + 1])


def build_revision_messages(request: RevisionRequest, template_id: str = TEMPLATE) -> list[dict]:
    """The chat messages of one revision request."""
    t = load_template(template_id)
    earlier = "\n".join(f"- candidate {e.get('candidate')}: {json.dumps(e.get('delta'), sort_keys=True)} -> "
                        f"{e.get('outcome')}: {e.get('reason', '')}" for e in request.earlier) or "(none)"
    related = "\n\n".join(as_text(i, 1500) for i in request.related[:3]) or "(none)"
    entries = "\n".join(json.dumps(e.content(), sort_keys=True) for e in request.knowledge.entries) or "(empty)"
    features = "\n".join(f"- {f.name} ({f.type}{', ' + f.unit if f.unit not in ('', '-') else ''}"
                         f"{': ' + ', '.join(f.choices) if f.choices else ''}): {f.description}"
                         for f in FEATURES.values())
    user = t.render("user", dossier=as_text(request.trigger), earlier=earlier, related=related,
                    version=request.knowledge.version, entries=entries, features=features, tags=_tag_table())
    return [{"role": "system", "content": t.render("system")}, {"role": "user", "content": user}]


class OpenAIReviser(KnowledgeReviser):
    """Knowledge revision by an LLM on an OpenAI-compatible server (see the module docstring)."""

    name = "openai"
    deterministic = False

    def __init__(self, base_url: str | None = None, model: str | None = None, *, api_key: str | None = None,
                 timeout: float = DEFAULT_TIMEOUT,
                 max_retries: int = 2, temperature: float | None = DEFAULT_TEMPERATURE, template: str = TEMPLATE,
                 retry: RetryPolicy | None = None):
        if not isinstance(base_url, str) or not base_url.startswith(("http://", "https://")):
            raise ConfigError(f"--reviser openai needs --base-url, an http(s) URL such as http://localhost:11434/v1, "
                              f"got {base_url!r}")
        if not isinstance(model, str) or not model.strip():
            raise ConfigError("--reviser openai needs --model")
        load_template(template)  # a ConfigError now rather than at the first revision
        key, self._key_source = resolve_api_key(api_key)
        self.model = model
        self.temperature = temperature
        self.template = template
        self._client = OpenAIChatClient(base_url, key, timeout=float(timeout),
                                        retry=retry if retry is not None else RetryPolicy(max_retries=max_retries))
        self._secret = key
        register_secret(key)

    def __repr__(self) -> str:
        return f"OpenAIReviser(base_url={self._client.base_url!r}, model={self.model!r})"

    def describe(self) -> dict:
        return {"name": self.name, "deterministic": False, "model": self.model, "template": self.template,
                "base_url": safe_url(self._client.base_url), "api_key_source": self._key_source}

    def _scrub(self, text: str | None) -> str | None:
        return None if text is None else redact_text(text, (self._secret,) if self._secret else ())

    def revise(self, request: RevisionRequest) -> Revision:
        messages = build_revision_messages(request, self.template)
        chat = ChatRequest(self.model, messages, response_format={"type": "json_object"}, temperature=self.temperature)
        outcome = self._client.complete(chat)
        call = {"role": "revision", "model": self.model, "request_hash": chat.hash, "latency": outcome.latency,
                "retries": outcome.retries, "response": self._scrub(outcome.content), "error": self._scrub(outcome.error),
                "usage": outcome.usage}
        if not outcome.ok:
            return Revision(None, error=f"server: {self._scrub(outcome.error)}", calls=(call,))
        if outcome.refusal:
            return Revision(None, error=f"the revision model refused: {quote(outcome.refusal)}", calls=(call,))
        text = strip_thinking(outcome.content or "")
        data, problem = extract_json(text)
        if data is None:
            return Revision(None, error=f"malformed reply: {problem or 'no JSON object'} ({quote(text)})",
                            raw=self._scrub(text), calls=(call,))
        try:
            delta = parse_delta(data)
            check_delta(delta, request.knowledge)
        except KnowledgeFormatError as exc:
            return Revision(None, error=f"rejected delta: {exc}", raw=self._scrub(text), calls=(call,))
        return Revision(delta, raw=self._scrub(text), calls=(call,))
