"""Keep numba's on-disk cache of the compiled kernels consistent with the sources.

Numba invalidates a cached function only when *its own* source file changes, but the kernels of
``envs/kernel.py`` inline code from the other modules listed in :data:`SOURCES`: after an edit (or a
``git pull``) of one of those, a stale cached kernel can be loaded, with wrong results or a crash.
So, once per process and before anything is compiled, this compares a hash of all the compiled
sources with the one recorded beside the cache and, if they differ, removes the cache files of
these modules (they are rebuilt on first use). Installed, unchanged sources cost one hash of
~60 kB. A cache numba keeps elsewhere (``NUMBA_CACHE_DIR``) is not managed here.
"""

from __future__ import annotations

import hashlib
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
)
"""The modules with cached compiled functions (they call into each other), and the layout whose
offsets the kernels freeze as constants."""
_STAMP = "sc_attitude_env-jit-sources.sha256"


def sources_digest() -> str:
    h = hashlib.sha256()
    for rel in SOURCES:
        h.update(rel.encode())
        h.update((_ROOT / rel).read_bytes())
    return h.hexdigest()


def check() -> bool:
    """Clear stale cache files if the sources changed since they were written; True if it cleared."""
    try:
        digest = sources_digest()
        dirs = sorted({(_ROOT / rel).parent / "__pycache__" for rel in SOURCES})
        stamp = dirs[0] / _STAMP
        if stamp.is_file() and stamp.read_text().strip() == digest:
            return False
        stems = {Path(rel).stem for rel in SOURCES}
        for d in dirs:
            if d.is_dir():
                for f in d.iterdir():
                    if f.suffix in (".nbi", ".nbc") and f.name.split(".", 1)[0] in stems:
                        f.unlink(missing_ok=True)
        dirs[0].mkdir(exist_ok=True)
        stamp.write_text(digest + "\n")
        return True
    except OSError:  # read-only install: numba then caches elsewhere or not at all
        return False
