"""A private DDS domain, localhost only, for tests, benchmarks and tools: no other ROS graph
on the machine or the network reaches what runs there, and it disturbs none.

A domain is claimed with an exclusive lock on `<tmp>/dec_ros_domains/<id>.lock`, held for
the life of the claiming process (the kernel drops it at exit, SIGKILL included), so two
test runs on one machine, or two pytest-xdist workers, never share a domain. env.sh's
`dec_private_domain` claims from the same files for the shell scripts."""

import fcntl
import os
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import Dict, Iterator, MutableMapping, Optional, TextIO, Tuple

# every RMW accepts ids below 233 (Fast DDS: 7400 + 250 * id + offsets < 65536); 0-99 are
# left to the users' own graphs
DOMAINS = range(100, 233)
_claimed: Optional[int] = None
_held_lock: Optional[TextIO] = None


def lock_dir() -> Path:
    return Path(tempfile.gettempdir()) / 'dec_ros_domains'


def claim_domain(directory: Optional[Path] = None) -> int:
    """This process's domain: the first of DOMAINS whose lock no live process holds, the
    same one on every later call."""
    global _claimed, _held_lock
    if _claimed is None:
        _claimed, _held_lock = _lock_free_domain(directory)
    return _claimed


@contextmanager
def spare_domain(directory: Optional[Path] = None) -> Iterator[Dict[str, str]]:
    """Another free domain, held until the block ends: the environment for processes that a
    test runs side by side, each graph apart from the others and from the test's own."""
    domain, lock = _lock_free_domain(directory)
    try:
        yield _environment(domain)
    finally:
        lock.close()


def _lock_free_domain(directory: Optional[Path]) -> Tuple[int, TextIO]:
    directory = directory or lock_dir()
    directory.mkdir(parents=True, exist_ok=True)
    for domain in DOMAINS:
        handle = open(directory / f'{domain}.lock', 'a')
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            handle.close()
            continue
        return domain, handle
    raise RuntimeError(f'every DDS domain {DOMAINS.start}-{DOMAINS.stop - 1} is claimed by a '
                       f'live process (locks in {directory})')


def _environment(domain: int) -> Dict[str, str]:
    return {'ROS_DOMAIN_ID': str(domain),
            'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST',   # Kilted
            'ROS_LOCALHOST_ONLY': '1'}                      # Humble


def private_domain() -> Dict[str, str]:
    """The environment variables of this process's domain, for Kilted and for Humble."""
    return _environment(claim_domain())


def isolate_dds(environ: MutableMapping[str, str] = os.environ) -> None:
    """Put this process (and the processes it starts) in a private domain."""
    environ.update(private_domain())
