"""Independent trajectory validation (paper §III-A.3) and the evaluation metrics (§IV)."""

from parkmind.lazy import lazy_exports

# PEP 562: each name is imported from its module on first use, so importing the package is cheap
__getattr__, __dir__ = lazy_exports(__name__, {
    "parkmind.validation.metrics": ("Metrics", "compute_metrics"),
    "parkmind.validation.validator": (
        "ErrorKind",
        "ValidationError",
        "ValidationOptions",
        "ValidationReport",
        "validate",
    ),
})

__all__ = [
    "ErrorKind",
    "Metrics",
    "ValidationError",
    "ValidationOptions",
    "ValidationReport",
    "compute_metrics",
    "validate",
]
