"""The wall clock as the results store writes it."""

from __future__ import annotations

from datetime import datetime, timezone


def utc_now() -> str:
    """Current time, ISO 8601 UTC with microseconds (``2026-12-25T05:06:01.123456+00:00``)."""
    return datetime.now(timezone.utc).isoformat(timespec="microseconds")
