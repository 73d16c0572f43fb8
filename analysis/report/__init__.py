"""Self-contained HTML report of an optimisation job: figures as embedded PNGs, tables, verdicts."""
