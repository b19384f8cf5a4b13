"""The whole stack (one launch_all process) fed the sample scenario in a loop at real time,
reporting its resident memory growth, CPU use and callback exceptions as one JSON line.

    scripts/soak [--minutes 10]          (targets: memory growth < 5 %, 0 exceptions)

Memory growth is measured from the end of the first loop (models loaded, buffers warm) to
the end. The stack's own log is in <work dir>/logs/launch_all.log.
"""

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path
from typing import Optional, Sequence

from ament_index_python.packages import get_package_share_directory

from dec_bags.generate import SCENARIOS, write_bag
from dec_bags.player import BagPlayer
from dec_bags.processes import default_params_file, start_stack, stop_node
from dec_bags.replay import wait_until_ready
from dec_bags.ros_io import spun_node
from launch_all.core.nodes import DEFAULT_NODES, NODES

CLOCK_TICKS = os.sysconf('SC_CLK_TCK')
CRASH_MARKERS = ('Traceback (most recent call last)', 'Exception in callback')


def resident_mb(pid: int) -> float:
    for line in Path(f'/proc/{pid}/status').read_text().splitlines():
        if line.startswith('VmRSS:'):
            return int(line.split()[1]) / 1024
    raise RuntimeError(f'no VmRSS for process {pid}')


def cpu_seconds(pid: int) -> float:
    fields = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / CLOCK_TICKS     # utime + stime


def soak(minutes: float, work: Path, scenario: str = 'sample') -> dict:
    bag = write_bag(SCENARIOS[scenario](), work / 'bags')
    specs = [NODES[name] for name in DEFAULT_NODES]
    params = list(dict.fromkeys(default_params_file(spec) for spec in specs)) + [
        Path(get_package_share_directory('launch_all')) / 'config' / 'continuous_speech.yaml']
    with spun_node('dec_soak') as node:
        return _soak_stack(node, bag, specs, params, minutes, work, scenario)


def _soak_stack(node, bag: Path, specs, params, minutes: float, work: Path,
                scenario: str) -> dict:
    process = start_stack(specs, params, work / 'logs')
    player = BagPlayer(node, bag, rate=1.0)
    try:
        wait_until_ready(node, [process], 120)
        player.wait_for_subscribers(30)
        started, loops = time.monotonic(), 0
        cpu_start = cpu_seconds(process.popen.pid)
        warm_mb = None
        while time.monotonic() - started < minutes * 60 or loops == 0:
            player.play()
            loops += 1
            warm_mb = warm_mb or resident_mb(process.popen.pid)
            print(f'[soak] loop {loops}: {time.monotonic() - started:.0f} s, '
                  f'{resident_mb(process.popen.pid):.0f} MB', file=sys.stderr, flush=True)
        elapsed = time.monotonic() - started
        cpu = (cpu_seconds(process.popen.pid) - cpu_start) / elapsed
        final_mb = resident_mb(process.popen.pid)
        alive = process.popen.poll() is None
    finally:
        exit_code = stop_node(process)
        player.close()
    log = process.log_path.read_text(errors='replace')
    return {'minutes': round(elapsed / 60, 2), 'loops': loops, 'scenario': scenario,
            'rss_warm_mb': round(warm_mb, 1), 'rss_final_mb': round(final_mb, 1),
            'rss_growth_pct': round(100 * (final_mb - warm_mb) / warm_mb, 2),
            'cpu_cores': round(cpu, 2),
            'callback_exceptions': sum(log.count(marker) for marker in CRASH_MARKERS),
            'stayed_up': alive, 'exit_code': exit_code, 'log': str(process.log_path)}


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog='soak', description=__doc__.split('\n\n')[0])
    parser.add_argument('--minutes', type=float, default=10.0,
                        help='how long to loop (default 10; at least one loop)')
    parser.add_argument('--work', type=Path, help='work directory (default: a temporary one)')
    args = parser.parse_args(argv)
    work = args.work or Path(tempfile.mkdtemp(prefix='dec_soak_'))
    result = soak(args.minutes, work)
    print(json.dumps(result), flush=True)
    healthy = (result['rss_growth_pct'] < 5 and result['callback_exceptions'] == 0
               and result['stayed_up'] and result['exit_code'] == 0)
    return 0 if healthy else 1


if __name__ == '__main__':
    sys.exit(main())
