"""The offline knowledge self-evolution loop of SE-LLM-OCP (paper §III-B, Fig. 2).

:mod:`.loop` (``evolve``: evaluate, collect failures, revise, verify, promote), :mod:`.dossier`
(failure dossiers and their observed patterns), :mod:`.revisers` (``geometric``, ``openai``,
plugins), :mod:`.workdir` (the crash-safe evolve folder, resume) and :mod:`.training` (the
certified training suite). It sits above :mod:`parkmind.bench`, whose executors run every
verification, locally or on Ray. See ``docs/knowledge.md``.
"""

from parkmind.evolve.loop import EvolveConfig, EvolveProgress, EvolveSummary, evolve

__all__ = ["EvolveConfig", "EvolveProgress", "EvolveSummary", "evolve"]
