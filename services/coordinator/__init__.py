"""The restartable GA coordinator (state only in the database)."""

from services.coordinator.loop import Coordinator

__all__ = ["Coordinator"]
