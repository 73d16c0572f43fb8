"""Composite strategies: the phase that asked a generation and its least-squares start.

Revision ID: 0003
Revises: 0002
Create Date: 2026-12-24

Adds nullable columns only (existing rows keep their meaning: a single-strategy job has no
phase): ``generations.phase`` (String 16: ``start``, ``global`` or ``local``, :mod:`ga.auto`)
and ``generations.lsq_start`` (Integer: the least-squares start of a ``local`` generation,
0 = the best design of the earlier phases).
"""

from __future__ import annotations

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

# revision identifiers, used by Alembic.
revision: str = "0003"
down_revision: str | Sequence[str] | None = "0002"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    """Add the two nullable columns."""
    with op.batch_alter_table("generations") as batch:
        batch.add_column(sa.Column("phase", sa.String(length=16), nullable=True))
        batch.add_column(sa.Column("lsq_start", sa.Integer(), nullable=True))


def downgrade() -> None:
    """Drop them again."""
    with op.batch_alter_table("generations") as batch:
        batch.drop_column("lsq_start")
        batch.drop_column("phase")
