"""API keys: random tokens shown once, stored as SHA-256 hashes with a lookup prefix."""

from __future__ import annotations

import hashlib
import hmac
import secrets

from sqlalchemy import select
from sqlalchemy.orm import Session

from services.db.models import ApiKey, User, utcnow

KEY_PREFIX = "to_"  #: every key starts with this (recognisable in secret scanners)


def hash_key(key: str) -> str:
    """SHA-256 hex digest (keys carry 256 bits of entropy, so no slow KDF is needed)."""
    return hashlib.sha256(key.encode("utf-8")).hexdigest()


def create_key(session: Session, user_name: str) -> str:
    """A new key for ``user_name`` (the user is created if new); the only time it is visible."""
    name = user_name.strip()
    if not name or len(name) > 64:
        raise ValueError("--user: a name of 1 to 64 characters is required")
    user = session.scalars(select(User).where(User.name == name)).first()
    if user is None:
        user = User(name=name)
        session.add(user)
        session.flush()
    lookup = secrets.token_hex(6)
    key = f"{KEY_PREFIX}{lookup}_{secrets.token_urlsafe(32)}"
    session.add(ApiKey(user_id=user.id, prefix=lookup, key_hash=hash_key(key)))
    return key


def user_for_key(session: Session, key: str) -> User | None:
    """The user owning ``key`` (constant-time hash comparison), or None."""
    if not key.startswith(KEY_PREFIX):
        return None
    lookup = key[len(KEY_PREFIX) :].split("_", 1)[0]
    row = session.scalars(
        select(ApiKey).where(ApiKey.prefix == lookup, ApiKey.revoked_at.is_(None))
    ).first()
    if row is None or not hmac.compare_digest(row.key_hash, hash_key(key)):
        return None
    return session.get(User, row.user_id)


def list_keys(session: Session, user_name: str | None = None) -> list[dict]:
    """The keys (never their secret): ``{prefix, user, created_at, revoked_at}``, oldest first,
    of every user or of ``user_name``."""
    q = select(ApiKey, User.name).join(User, User.id == ApiKey.user_id).order_by(ApiKey.id)
    if user_name is not None:
        q = q.where(User.name == user_name)
    return [
        {"prefix": f"{KEY_PREFIX}{k.prefix}", "user": name, "created_at": k.created_at,
         "revoked_at": k.revoked_at}
        for k, name in session.execute(q)
    ]  # fmt: skip


def revoke_key(session: Session, prefix: str) -> bool:
    """Revoke the key whose lookup prefix is ``prefix`` (as ``list_keys`` shows it, with or
    without ``to_``, or the whole key); False if there is no such active key."""

    lookup = prefix.strip().removeprefix(KEY_PREFIX).split("_", 1)[0]
    row = session.scalars(
        select(ApiKey).where(ApiKey.prefix == lookup, ApiKey.revoked_at.is_(None))
    ).first()
    if row is None:
        return False
    row.revoked_at = utcnow()
    return True
