"""Shared pytest configuration.

Hypothesis profiles: ``default`` explores new examples on every run (as a developer wants);
``ci`` (``HYPOTHESIS_PROFILE=ci``, set by ``.ci/run``) is derandomized, so CI is repeatable and
a failure reproduces on any machine with the same command.
"""

import os

from hypothesis import settings

settings.register_profile("ci", derandomize=True, print_blob=True)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))
