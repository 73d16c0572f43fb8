"""Database: models, engine/transactions, event log, migrations."""
