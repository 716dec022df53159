"""Numba's on-disk cache of the compiled kernels, keyed by a hash of all the compiled sources.

Numba invalidates a cached function only when *its own* source file changes, but the kernels of
``envs/kernel.py`` inline code from the other modules listed in :data:`SOURCES`: after an edit (or
a ``git pull``) of one of those, numba alone would load a stale kernel, with wrong results or a
crash. So the cache files of these modules live in a directory named after the SHA-256 of all of
:data:`SOURCES` together (``__pycache__/numba-<digest>/`` next to each module, or the same
sub-directory of the user-wide numba cache or of ``NUMBA_CACHE_DIR``): sources that differ in any
byte never share a directory, so no process can find an entry compiled from other sources.

That is sound under concurrent processes too. A process that imported the package before an
edit keeps compiling and writing the old code, but into the old digest's directory, which a
process started after the edit never reads (it was the race of the previous scheme, which deleted
stale files at import: a process still running the old code wrote a new specialisation after the
purge, and the next process loaded it). Importing the package deletes nothing; directories of
old digests stay until :func:`prune` (``python -m sc_attitude_env.cache --prune``) removes
them.

Mechanism: :func:`install` (called by ``sc_attitude_env/__init__.py`` before any compiled module
is imported) puts a cache locator in front of numba's own (``numba.core.caching``); it claims
only the functions defined in :data:`SOURCES`, other numba code is cached as numba does by default.
"""

from __future__ import annotations

import hashlib
import os
import shutil
from pathlib import Path

_ROOT = Path(__file__).resolve().parent
SOURCES = (
    "core/dynamics.py",
    "core/wheels.py",
    "core/disturbance.py",
    "core/uncertainty.py",
    "core/spacecraft.py",
    "core/sensors.py",
    "core/actuators.py",
    "envs/rng.py",
    "envs/ziggurat.py",
    "envs/episode.py",
    "envs/layout.py",
    "envs/kernel.py",
    "envs/gnc.py",
)
"""The modules with cached compiled functions (they call into each other), and the layout whose
offsets the kernels freeze as constants."""
_PREFIX = "numba-"


def sources_digest() -> str:
    """SHA-256 of the names and bytes of :data:`SOURCES` (hex)."""
    h = hashlib.sha256()
    for rel in SOURCES:
        h.update(rel.encode())
        h.update((_ROOT / rel).read_bytes())
    return h.hexdigest()


_DIGEST: str | None = None
_FILES = frozenset(os.path.normcase(str(_ROOT / rel)) for rel in SOURCES)


def cache_dir_name() -> str:
    """``numba-<first 20 hex digits of the digest>``: the cache sub-directory of these sources."""
    return _PREFIX + (_DIGEST or sources_digest())[:20]


def _ours(py_file: str) -> bool:
    return os.path.normcase(os.path.abspath(py_file)) in _FILES


def _make_locators():
    from numba.core import caching

    class _Keyed:
        """Mixin: the base locator's directory plus the digest sub-directory; only our files."""

        def __init__(self, py_func, py_file):
            super().__init__(py_func, py_file)
            self._cache_path = os.path.join(self._cache_path, cache_dir_name())

        @classmethod
        def from_function(cls, py_func, py_file):
            if not _ours(py_file):
                return None
            return super().from_function(py_func, py_file)

    bases = []
    for name in ("UserProvidedCacheLocator", "InTreeCacheLocator", "UserWideCacheLocator"):
        base = getattr(caching, name, None) or getattr(caching, "_" + name, None)
        if base is not None:
            bases.append(type("SourcesKeyed" + name, (_Keyed, base), {}))
    return bases


_INSTALLED = False


def install() -> bool:
    """Key the cache of :data:`SOURCES` by their digest (idempotent; True once installed).

    Must run before the compiled modules are imported (numba picks a function's cache locator
    when the function is decorated). Returns False, and leaves numba's default caching, if the
    sources cannot be read or numba's cache machinery is not the expected one.
    """
    global _DIGEST, _INSTALLED
    if _INSTALLED:
        return True
    try:
        _DIGEST = sources_digest()
        from numba.core import caching

        impl = getattr(caching, "CacheImpl", None) or caching._CacheImpl
        classes = impl._locator_classes
        ours = _make_locators()
        if not ours:
            return False
        # UserProvided first (it applies only when NUMBA_CACHE_DIR is set), as in numba's own list
        impl._locator_classes = [*ours, *[c for c in classes if c not in ours]]
    except (OSError, AttributeError, ImportError):  # pragma: no cover - unexpected numba layout
        return False
    _INSTALLED = True
    return True


def cache_roots() -> list[Path]:
    """The directories that hold digest sub-directories (next to each module, user-wide cache)."""
    roots = sorted({(_ROOT / rel).parent / "__pycache__" for rel in SOURCES})
    try:
        from numba.core import config
        from numba.misc.appdirs import AppDirs

        user = Path(AppDirs(appname="numba", appauthor=False).user_cache_dir)
        provided = Path(config.CACHE_DIR) if config.CACHE_DIR else None
        for base in (user, provided):
            if base is not None and base.is_dir():
                roots += [p for p in base.iterdir() if p.is_dir() and p.name.startswith(("core_", "envs_"))]
    except ImportError:  # pragma: no cover
        pass
    return roots


def prune(dry_run: bool = False) -> list[Path]:
    """Remove the cache directories of other digests (old sources); return them. Never at import:
    another process may still be running those sources."""
    keep = cache_dir_name()
    gone = []
    for root in cache_roots():
        if not root.is_dir():
            continue
        for d in root.iterdir():
            if d.is_dir() and d.name.startswith(_PREFIX) and d.name != keep:
                gone.append(d)
                if not dry_run:
                    shutil.rmtree(d, ignore_errors=True)
    return gone
