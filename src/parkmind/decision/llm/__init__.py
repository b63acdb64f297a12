"""LLM deciders: ``openai`` (any OpenAI-compatible chat-completions server) and ``replay``
(answers from a recorded transcript). See ``docs/decision-llm.md``.

Modules: :mod:`.prompts` (versioned templates in ``templates/``), :mod:`.messages` (the decision
and feedback requests), :mod:`.reply` (JSON extraction and plan checks), :mod:`.client` (the
HTTP exchange with retries), :mod:`.transcript` (JSONL records, request hash), :mod:`.core`
(the shared decider logic), :mod:`.openai_decider`, :mod:`.replay`.
"""

from parkmind.decision.llm.client import ChatOutcome, ChatRequest, OpenAIChatClient, RetryPolicy
from parkmind.decision.llm.core import ChatDecider, LLMSettings
from parkmind.decision.llm.openai_decider import API_KEY_ENV, PLACEHOLDER_API_KEY, OpenAIDecider, resolve_api_key
from parkmind.decision.llm.prompts import PromptTemplate, available_templates, load_template
from parkmind.decision.llm.replay import ReplayDecider
from parkmind.decision.llm.reply import MAX_ANCHOR_PENETRATION, ReplyCheck, check_reply, extract_json
from parkmind.decision.llm.transcript import (
    TRANSCRIPT_FORMAT,
    Transcript,
    TranscriptError,
    TranscriptWriter,
    read_transcript,
    record_request_hash,
    request_hash,
)

__all__ = [
    "API_KEY_ENV",
    "MAX_ANCHOR_PENETRATION",
    "PLACEHOLDER_API_KEY",
    "TRANSCRIPT_FORMAT",
    "ChatDecider",
    "ChatOutcome",
    "ChatRequest",
    "LLMSettings",
    "OpenAIChatClient",
    "OpenAIDecider",
    "PromptTemplate",
    "ReplayDecider",
    "ReplyCheck",
    "RetryPolicy",
    "Transcript",
    "TranscriptError",
    "TranscriptWriter",
    "available_templates",
    "check_reply",
    "extract_json",
    "load_template",
    "read_transcript",
    "record_request_hash",
    "request_hash",
    "resolve_api_key",
]
