"""The compiled-code cache is keyed by the hash of all compiled sources: sound under source edits
and concurrent processes (the race below served a stale kernel with the previous scheme)."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import sc_attitude_env
from sc_attitude_env import _jit_cache

PKG = Path(sc_attitude_env.__file__).resolve().parent

# a compiled function of kernel.py that inlines one of dynamics.py: an edit of dynamics.py alone
# changes its result, and numba's own check (kernel.py's source stamp) does not see it
PROBE_DYNAMICS = """

@_jit_inline
def _probe_factor():
    return 2.0
"""
PROBE_KERNEL = """

from sc_attitude_env.core.dynamics import _probe_factor  # noqa: E402


@_jit
def _cache_probe(x):
    return x * _probe_factor()
"""
RUN = """
import sys
import numpy as np
from sc_attitude_env.envs import kernel as K
print(K._cache_probe({first}), flush=True)
if {wait}:
    sys.stdin.readline()  # wait: the sources are edited and another process runs meanwhile
    print(K._cache_probe(np.int64(1)), flush=True)  # a new specialisation, of the old source
"""


def _python(root: Path, first: str, wait: bool = False) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": str(root)}
    env.pop("NUMBA_CACHE_DIR", None)
    code = RUN.format(first=first, wait=wait)
    return subprocess.Popen(
        [sys.executable, "-c", code], cwd=root, env=env, stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True
    )


def _out(p: subprocess.Popen) -> list[float]:
    out, _ = p.communicate(timeout=300)
    assert p.returncode == 0
    return [float(x) for x in out.split()]


def test_cache_race_never_serves_stale_code(tmp_path):
    """A runs the old sources; the sources change; B runs the new ones; A then compiles (and
    caches) a new specialisation from the old sources; C, started last, must run the new sources."""
    root = tmp_path / "checkout"
    shutil.copytree(PKG, root / "sc_attitude_env", ignore=shutil.ignore_patterns("__pycache__"))
    dyn, ker = root / "sc_attitude_env/core/dynamics.py", root / "sc_attitude_env/envs/kernel.py"
    dyn.write_text(dyn.read_text() + PROBE_DYNAMICS)
    ker.write_text(ker.read_text() + PROBE_KERNEL)

    a = _python(root, "1.0", wait=True)
    assert float(a.stdout.readline()) == 2.0  # A: old sources, float64 compiled and cached
    dyn.write_text(dyn.read_text().replace("return 2.0", "return 3.0"))  # the edit (a git pull)
    assert _out(_python(root, "1.0")) == [3.0]  # B: new sources
    a.stdin.write("go\n")
    a.stdin.flush()
    assert _out(a) == [2.0]  # A wrote an int64 specialisation compiled from the old sources
    assert _out(_python(root, "np.int64(1)")) == [3.0]  # C: never the stale entry
    dirs = sorted(p.name for p in (root / "sc_attitude_env/envs/__pycache__").iterdir() if p.is_dir())
    assert len(dirs) == 2 and all(re.fullmatch(r"numba-[0-9a-f]{20}", d) for d in dirs), dirs


def test_import_deletes_nothing(tmp_path):
    root = tmp_path / "checkout"
    shutil.copytree(PKG, root / "sc_attitude_env", ignore=shutil.ignore_patterns("__pycache__"))
    cache = root / "sc_attitude_env/envs/__pycache__"
    cache.mkdir()
    old = [cache / "kernel._sample-1.py311.nbi", cache / "numba-0123456789abcdef0123" / "kernel.x.nbi"]
    old[1].parent.mkdir()
    for f in old:
        f.write_text("old")
    env = {**os.environ, "PYTHONPATH": str(root)}
    subprocess.run([sys.executable, "-c", "import sc_attitude_env.envs.kernel"], cwd=root, env=env, check=True)
    assert all(f.exists() for f in old)


def test_every_compiled_module_is_hashed():
    """Each module of the package that uses numba is in SOURCES (else its edits would not change
    the digest)."""
    uses = {
        str(p.relative_to(PKG))
        for p in PKG.rglob("*.py")
        if p.name != "_jit_cache.py" and re.search(r"^\s*(import numba|from numba)", p.read_text(), re.M)
    }
    assert uses <= set(_jit_cache.SOURCES), sorted(uses - set(_jit_cache.SOURCES))


def test_this_process_uses_the_keyed_directory():
    from sc_attitude_env.envs import kernel as K

    if not K.step_serial.stats.cache_path:  # pragma: no cover - a read-only install without a cache
        pytest.skip("no cache path")
    assert Path(K.step_serial.stats.cache_path).name == _jit_cache.cache_dir_name()
    assert _jit_cache.cache_dir_name() == "numba-" + _jit_cache.sources_digest()[:20]


def test_cache_cli_lists_then_prunes_old_digests_only(tmp_path):
    """``python -m sc_attitude_env.cache``: a dry run lists the directories of other digests,
    ``--prune`` removes them and keeps this digest's, an unknown flag exits 2; no warning (runpy's
    RuntimeWarning when the module run is one the package imports first)."""
    root = tmp_path / "checkout"
    shutil.copytree(PKG, root / "sc_attitude_env", ignore=shutil.ignore_patterns("__pycache__"))
    cache = root / "sc_attitude_env/envs/__pycache__"
    old, keep = cache / "numba-0123456789abcdef0123", cache / _jit_cache.cache_dir_name()
    for d in (old, keep):
        d.mkdir(parents=True)
        (d / "kernel.x.nbi").write_text("x")
    user = tmp_path / "user"  # the user-wide numba cache of the child: not this machine's
    env = {**os.environ, "PYTHONPATH": str(root), "XDG_CACHE_HOME": str(user), "NUMBA_CACHE_DIR": str(user / "numba")}
    env.pop("PYTHONWARNINGS", None)

    def run(*flags: str) -> subprocess.CompletedProcess:
        cmd = [sys.executable, "-W", "error::RuntimeWarning", "-m", "sc_attitude_env.cache", *flags]
        return subprocess.run(cmd, cwd=root, env=env, capture_output=True, text=True)

    dry = run()
    assert dry.returncode == 0, dry.stderr
    assert f"old (remove with --prune): {old}" in dry.stdout and str(keep) not in dry.stdout
    assert old.is_dir() and "Warning" not in dry.stderr
    pruned = run("--prune")
    assert pruned.returncode == 0 and f"removed: {old}" in pruned.stdout
    assert not old.exists() and keep.is_dir()
    bad = run("--prunee")
    assert bad.returncode == 2 and "--prunee" in bad.stderr
