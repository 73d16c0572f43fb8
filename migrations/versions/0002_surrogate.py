"""Surrogate-assisted optimization: a generation's phase, a row's scope and meta-model error.

Revision ID: 0002
Revises: 0001
Create Date: 2026-12-13

Adds nullable columns only (existing rows keep their meaning: scope None = every OMC):
``generations.surrogate`` (JSON), ``individuals.scope`` (String 16), ``individuals.meta_error``
(Float), ``individuals.meta_omc`` (JSON). See ``analysis/drivers/surrogate.py`` (formerly
``services/coordinator/surrogate.py``).
"""

from __future__ import annotations

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

# revision identifiers, used by Alembic.
revision: str = "0002"
down_revision: str | Sequence[str] | None = "0001"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    """Add the four nullable columns."""
    with op.batch_alter_table("generations") as batch:
        batch.add_column(sa.Column("surrogate", sa.JSON(), nullable=True))
    with op.batch_alter_table("individuals") as batch:
        batch.add_column(sa.Column("scope", sa.String(length=16), nullable=True))
        batch.add_column(sa.Column("meta_error", sa.Float(), nullable=True))
        batch.add_column(sa.Column("meta_omc", sa.JSON(), nullable=True))


def downgrade() -> None:
    """Drop them again."""
    with op.batch_alter_table("individuals") as batch:
        batch.drop_column("meta_omc")
        batch.drop_column("meta_error")
        batch.drop_column("scope")
    with op.batch_alter_table("generations") as batch:
        batch.drop_column("surrogate")
