"""The whole stack (one launch_all process) fed the sample scenario in a loop at real time,
reporting its resident memory growth, CPU use and callback exceptions as one JSON line.

    scripts/soak [--minutes 10] [--warm-up-s 60]

Targets (memory_trend): memory growth from warm-up to the end < 5 %, growth per minute after
warm-up < 0.5 % of the warm size, 0 callback exceptions, a clean exit. Memory is sampled at
the end of each loop; warm is the first sample after --warm-up-s, once every buffer has
reached its working size (WARM_UP_S). The stack's own log is in <work dir>/logs/launch_all.log.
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
from dec_bags.memory_trend import memory_trend
from dec_bags.player import BagPlayer
from dec_bags.processes import default_params_file, start_stack, stop_node
from dec_bags.replay import wait_until_ready
from dec_bags.ros_io import spun_node
from launch_all.core.nodes import DEFAULT_NODES, NODES

CLOCK_TICKS = os.sysconf('SC_CLK_TCK')
CRASH_MARKERS = ('Traceback (most recent call last)', 'Exception in callback')
# Measured per node (docs/soak.md): face_detection grows ~47 MB the first time it reads a
# whole frame (its detector's ONNX Runtime arena takes the frame-sized buffers; on the
# sample that is when the replay loops and no person detection matches the first frames,
# 8 to 32 s in, by load), speech_recognition ~13 MB over its 42 s of audio history.
WARM_UP_S = 60.0


def resident_mb(pid: int) -> float:
    for line in Path(f'/proc/{pid}/status').read_text().splitlines():
        if line.startswith('VmRSS:'):
            return int(line.split()[1]) / 1024
    raise RuntimeError(f'no VmRSS for process {pid}')


def cpu_seconds(pid: int) -> float:
    fields = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / CLOCK_TICKS     # utime + stime


def soak(minutes: float, work: Path, warm_up_s: float = WARM_UP_S,
         scenario: str = 'sample') -> dict:
    bag = write_bag(SCENARIOS[scenario](), work / 'bags')
    specs = [NODES[name] for name in DEFAULT_NODES]
    params = list(dict.fromkeys(default_params_file(spec) for spec in specs)) + [
        Path(get_package_share_directory('launch_all')) / 'config' / 'continuous_speech.yaml']
    with spun_node('dec_soak') as node:
        return _soak_stack(node, bag, specs, params, minutes, warm_up_s, work, scenario)


def _soak_stack(node, bag: Path, specs, params, minutes: float, warm_up_s: float,
                work: Path, scenario: str) -> dict:
    process = start_stack(specs, params, work / 'logs')
    player = BagPlayer(node, bag, rate=1.0)
    try:
        wait_until_ready(node, [process], 120)
        player.wait_for_subscribers(30)
        started, samples = time.monotonic(), []
        cpu_start = cpu_seconds(process.popen.pid)
        while time.monotonic() - started < minutes * 60 or not samples:
            player.play()
            samples.append((time.monotonic() - started, resident_mb(process.popen.pid)))
            print(f'[soak] loop {len(samples)}: {samples[-1][0]:.0f} s, {samples[-1][1]:.0f} MB',
                  file=sys.stderr, flush=True)
        elapsed = time.monotonic() - started
        cpu = (cpu_seconds(process.popen.pid) - cpu_start) / elapsed
        alive = process.popen.poll() is None
    finally:
        exit_code = stop_node(process)
        player.close()
    log = process.log_path.read_text(errors='replace')
    trend = memory_trend(samples, warm_up_s)
    return {'minutes': round(elapsed / 60, 2), 'loops': len(samples), 'scenario': scenario,
            'warm_up_s': round(trend.warm_up_s, 1), 'rss_warm_mb': round(trend.warm_mb, 1),
            'rss_final_mb': round(trend.final_mb, 1),
            'rss_growth_pct': round(trend.growth_pct, 2),
            'rss_growth_mb_per_min': round(trend.slope_mb_per_min, 2),
            'rss_growth_pct_per_min': round(trend.slope_pct_per_min, 3),
            'memory_healthy': trend.healthy, 'cpu_cores': round(cpu, 2),
            'callback_exceptions': sum(log.count(marker) for marker in CRASH_MARKERS),
            'stayed_up': alive, 'exit_code': exit_code, 'log': str(process.log_path)}


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog='soak', description=__doc__.split('\n\n')[0])
    parser.add_argument('--minutes', type=float, default=10.0,
                        help='how long to loop (default 10; at least one loop)')
    parser.add_argument('--warm-up-s', type=float, default=WARM_UP_S,
                        help=f'memory is judged from the first loop ending after this '
                             f'(default {WARM_UP_S:.0f})')
    parser.add_argument('--work', type=Path, help='work directory (default: a temporary one)')
    args = parser.parse_args(argv)
    work = args.work or Path(tempfile.mkdtemp(prefix='dec_soak_'))
    result = soak(args.minutes, work, args.warm_up_s)
    print(json.dumps(result), flush=True)
    healthy = (result['memory_healthy'] and result['callback_exceptions'] == 0
               and result['stayed_up'] and result['exit_code'] == 0)
    return 0 if healthy else 1


if __name__ == '__main__':
    sys.exit(main())
