"""The offline knowledge self-evolution loop of SE-LLM-OCP (paper §III-B, Fig. 2).

:mod:`.loop` (``evolve``: evaluate, collect failures, revise, verify, promote), :mod:`.dossier`
(failure dossiers and their observed patterns), :mod:`.revisers` (``geometric``, ``openai``,
plugins), :mod:`.workdir` (the crash-safe evolve folder, resume) and :mod:`.training` (the
certified training suite). It sits above :mod:`parkmind.bench`, whose executors run every
verification, locally or on Ray. See ``docs/knowledge.md``.
"""

from parkmind.lazy import lazy_exports

# PEP 562: each name is imported from its module on first use, so importing the package is cheap
__getattr__, __dir__ = lazy_exports(__name__, {
    "parkmind.evolve.loop": ("EvolveConfig", "EvolveProgress", "EvolveSummary", "evolve"),
})

__all__ = ["EvolveConfig", "EvolveProgress", "EvolveSummary", "evolve"]
