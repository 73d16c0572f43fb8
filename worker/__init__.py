"""Celery workers: the app (``worker.app``) and the one task ``evaluate_batch`` (thin: claim the
rows, call ``sim.evaluate`` once for the batch, store the results first-writer-wins)."""
