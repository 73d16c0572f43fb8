"""Distributed execution against real Redis, PostgreSQL and worker/coordinator processes."""
