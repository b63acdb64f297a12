"""Independent trajectory validation (paper §III-A.3) and the evaluation metrics (§IV)."""

from parkmind.validation.metrics import Metrics, compute_metrics
from parkmind.validation.validator import (
    ErrorKind,
    ValidationError,
    ValidationOptions,
    ValidationReport,
    validate,
)

__all__ = [
    "ErrorKind",
    "Metrics",
    "ValidationError",
    "ValidationOptions",
    "ValidationReport",
    "compute_metrics",
    "validate",
]
