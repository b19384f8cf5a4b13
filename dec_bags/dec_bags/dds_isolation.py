"""A private DDS domain, localhost only, for tests, benchmarks and tools: no other ROS graph
on the machine or the network reaches what runs there, and it disturbs none.
(The shell scripts do the same with env.sh's `dec_private_domain`.)"""

import os
from typing import Dict, MutableMapping, Optional


def private_domain(seed: Optional[int] = None) -> Dict[str, str]:
    """The environment variables of a domain of its own (from `seed`, else the pid), in the
    range below 233 that every RMW accepts; for Kilted and for Humble."""
    seed = os.getpid() if seed is None else seed
    return {'ROS_DOMAIN_ID': str(100 + seed % 100),
            'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST',   # Kilted
            'ROS_LOCALHOST_ONLY': '1'}                      # Humble


def isolate_dds(environ: MutableMapping[str, str] = os.environ) -> None:
    """Put this process (and the processes it starts) in a private domain."""
    environ.update(private_domain())
