"""Provenance of generated results, and writing them so that an interrupted run leaves old files intact."""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import tempfile
from importlib import metadata
from pathlib import Path

__all__ = ["git_revision", "package_versions", "source_digest", "provenance", "atomic_write", "atomic_save"]

_PACKAGES = ("incipient", "numpy", "scipy", "numba", "matplotlib", "papermill", "jupyter-book")


def git_revision(path=None) -> str:
    """Short git revision of the repository holding ``path`` ('+dirty' when it has changes)."""
    here = Path(path or __file__).resolve().parent
    try:
        rev = subprocess.run(["git", "rev-parse", "--short=12", "HEAD"], cwd=here, capture_output=True,
                             text=True, timeout=10).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=here,
                               capture_output=True, text=True, timeout=10).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return (rev + ("+dirty" if dirty else "")) if rev else "unknown"


def package_versions() -> dict:
    out = {}
    for name in _PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = None
    return out


def source_digest() -> str:
    """Hash of the library's source files: a cache key that changes whenever the physics does."""
    root = Path(__file__).resolve().parent
    h = hashlib.sha256()
    for p in sorted(root.rglob("*.py")):
        h.update(str(p.relative_to(root)).encode())
        h.update(p.read_bytes())
    return h.hexdigest()[:12]


def provenance(params, notebook: str | None = None, extra: dict | None = None) -> dict:
    """Parameters, their hash, the git revision, the library hash and package versions."""
    d = {"parameters": params.as_dict(), "parameters_hash": params.digest(), "git_revision": git_revision(),
         "source_digest": source_digest(), "packages": package_versions()}
    if notebook:
        d["notebook"] = notebook
    if extra:
        d.update(extra)
    return d


def atomic_write(path, text: str) -> None:
    """Write text to ``path`` through a temporary file and a rename."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
    with os.fdopen(fd, "w", newline="") as fh:
        fh.write(text)
    os.replace(tmp, path)


def atomic_save(fig, path, **kw) -> None:
    """Save a matplotlib figure through a temporary file and a rename (deterministic metadata)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.stem + ".tmp" + path.suffix)
    meta = {"Software": None} if path.suffix == ".png" else {"Date": None, "Creator": None}
    fig.savefig(tmp, metadata=meta, **kw)
    os.replace(tmp, path)


def dumps(obj) -> str:
    return json.dumps(obj, indent=2, sort_keys=True) + "\n"
