"""The compiled-kernel cache on the command line: ``python -m sc_attitude_env.cache [--prune]``.

Prints the digest of the compiled sources and the cache sub-directory this checkout uses, and
lists the directories of other digests (old sources, see :mod:`sc_attitude_env._jit_cache`);
``--prune`` removes them. Run it when no other process of an older checkout is running: such a
process may still read its directory.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence

from sc_attitude_env import _jit_cache

__all__ = ["main"]


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m sc_attitude_env.cache", description=__doc__.splitlines()[0])
    parser.add_argument("--prune", action="store_true", help="remove the cache directories of other digests")
    args = parser.parse_args(argv)
    print(f"sources digest {_jit_cache.sources_digest()}; cache sub-directory {_jit_cache.cache_dir_name()}")
    verb = "removed" if args.prune else "old (remove with --prune)"
    for d in _jit_cache.prune(dry_run=not args.prune):
        print(f"{verb}: {d}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
