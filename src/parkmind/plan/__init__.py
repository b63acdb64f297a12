"""Maneuver plans (eq. 2) and their grounded form (Algorithm 1)."""
