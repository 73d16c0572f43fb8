"""The locked, tested dependency set (issue 20): ``requirements.lock``.

The lock pins every package of the environment the tests run in, the pins satisfy the ranges
``pyproject.toml`` gives library users, and the environment running these tests is exactly the
lock (so ``make test``, ``make demo`` and CI installed from it, not from the ranges).
"""

from __future__ import annotations

import re
import tomllib
from importlib import metadata

from packaging.requirements import Requirement
from packaging.utils import canonicalize_name

from tests.paths import REPO_ROOT

LOCK = REPO_ROOT / "requirements.lock"
_PIN = re.compile(r"^([A-Za-z0-9][A-Za-z0-9._-]*)==(\S+)$")


def locked() -> dict[str, str]:
    """``{canonical name: version}`` of the lock; every non-comment line must be a pin."""
    pins = {}
    for n, line in enumerate(LOCK.read_text().splitlines(), 1):
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        m = _PIN.match(line)
        assert m, f"requirements.lock line {n}: not an exact pin: {line!r}"
        pins[canonicalize_name(m.group(1))] = m.group(2)
    return pins


def _requirements() -> list[Requirement]:
    project = tomllib.loads((REPO_ROOT / "pyproject.toml").read_text())["project"]
    reqs = [*project["dependencies"], *(r for extra in project["optional-dependencies"].values()
                                        for r in extra)]  # fmt: skip
    return [Requirement(r) for r in reqs]


def test_every_pyproject_range_is_pinned_inside_it():
    pins = locked()
    for req in _requirements():
        name = canonicalize_name(req.name)
        assert name in pins, f"{req.name}: not in requirements.lock"
        assert req.specifier.contains(pins[name], prereleases=True), (
            f"{req.name}: locked {pins[name]} outside pyproject's {req.specifier}"
        )


def test_the_running_environment_is_the_lock():
    installed = {
        canonicalize_name(d.metadata["Name"]): d.version
        for d in metadata.distributions()
        if d.metadata["Name"] and canonicalize_name(d.metadata["Name"]) != "tireopt"
    }
    pins = locked()
    differ = {n: (v, installed.get(n)) for n, v in pins.items() if installed.get(n) != v}
    assert not differ, f"locked vs installed: {differ}"
    extra = sorted(set(installed) - set(pins))
    assert not extra, f"installed but not locked: {extra}"


def test_make_ci_and_the_dockerfile_install_from_the_lock():
    makefile = (REPO_ROOT / "Makefile").read_text()
    assert "--requirement $(LOCK)" in makefile and "LOCK   := requirements.lock" in makefile
    assert re.search(r"^\$\(STAMP\): pyproject\.toml \$\(LOCK\)$", makefile, re.M)
    assert "--constraint requirements.lock" in (REPO_ROOT / "Dockerfile").read_text()
    ci = (REPO_ROOT / ".ci" / "run").read_text()
    assert "make demo" in ci and "make test" in ci
    assert ci.index("make demo") < ci.index("make test")  # the demo on a cold cache first
