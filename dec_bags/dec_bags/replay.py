"""Replay a bag through workspace nodes and record their outputs.

    scripts/replay --bag IN --out OUT [--nodes person_detection,face_detection,...]
                   [--params-file F ...] [--rate R | --lockstep] [--record-inputs]
                   [--in-one-process]

Starts the named nodes as processes from the built workspace with their YAML configuration,
waits until they are ready, plays IN, records every output topic of those nodes into OUT
(rosbag2 MCAP), stops the nodes cleanly. Node logs go to OUT.logs/. Exits non-zero with a
message on any failure.
"""

import argparse
import sys
import time
from pathlib import Path
from typing import Dict, List, Sequence, Tuple

from dec_bags.player import BagPlayer, EchoTracker
from dec_bags.processes import (NodeProcess, NodeProcessError, default_params_file,
                                start_node, start_stack, stop_node)
from dec_bags.recorder import BagRecorder
from dec_bags.ros_io import spun_node
from launch_all.core.nodes import DEFAULT_NODES, DIAGNOSTICS, NODES, NodeSpec


class ReplayError(RuntimeError):
    pass


def parse_args(argv: Sequence[str]) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        prog='replay', description=__doc__.split('\n\n')[0],
        formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--bag', required=True, type=Path, help='input bag (directory)')
    parser.add_argument('--out', required=True, type=Path,
                        help='output bag directory (MCAP); must not exist')
    parser.add_argument('--nodes', default=','.join(DEFAULT_NODES),
                        help=f'comma-separated nodes to run (default: {",".join(DEFAULT_NODES)};'
                             f' known: {", ".join(NODES)})')
    parser.add_argument('--params-file', action='append', type=Path, default=[],
                        help='params YAML passed to every node (repeatable; default: each '
                             "node's package configuration)")
    parser.add_argument('--rate', type=float, default=1.0,
                        help='playback speed factor, 0 = as fast as possible (default 1); '
                             'with --lockstep, the pace between frames the nodes answer')
    parser.add_argument('--lockstep', action='store_true',
                        help='wait for the nodes to answer each frame before the next')
    parser.add_argument('--lockstep-timeout', type=float, default=10.0,
                        help='seconds to wait for one frame\'s answers (default 10)')
    parser.add_argument('--in-one-process', action='store_true',
                        help='run the nodes in one launch_all process instead of one each')
    parser.add_argument('--record-inputs', action='store_true',
                        help='record the played topics into OUT as well')
    parser.add_argument('--startup-timeout', type=float, default=60.0,
                        help='seconds for the nodes to become ready (default 60)')
    parser.add_argument('--settle', type=float, default=1.0,
                        help='after playback, wait until outputs are quiet this long (s)')
    parser.add_argument('--drain-timeout', type=float, default=30.0,
                        help='longest wait for outputs after playback (s)')
    args = parser.parse_args(argv)
    names = [n.strip() for n in args.nodes.split(',') if n.strip()]
    unknown = [n for n in names if n not in NODES]
    if unknown:
        parser.error(f'unknown node(s) {", ".join(unknown)}; known: {", ".join(NODES)}')
    args.node_specs = [NODES[n] for n in names]
    if not args.bag.exists():
        parser.error(f'bag {args.bag} does not exist')
    if args.out.exists():
        parser.error(f'output {args.out} exists already; choose another path or remove it')
    for params_file in args.params_file:
        if not params_file.is_file():
            parser.error(f'params file {params_file} does not exist')
    return args


def wait_until_ready(node, processes: List[NodeProcess], timeout: float) -> None:
    """Every node is up: its subscriptions to its inputs exist and are seen from here."""
    deadline = time.monotonic() + timeout
    waiting = list(processes)
    while waiting:
        for process in list(waiting):
            if process.popen.poll() is not None:
                raise ReplayError(
                    f'{process.spec.name} exited with code {process.popen.returncode} during '
                    f'start-up; log {process.log_path}:\n{process.log_tail()}')
            if all(is_ready(node, spec) for spec in process.node_specs):
                waiting.remove(process)
        if waiting and time.monotonic() > deadline:
            raise ReplayError(
                f'not ready after {timeout:.0f} s: {", ".join(p.spec.name for p in waiting)}; '
                f'logs in {waiting[0].log_path.parent}')
        time.sleep(0.05)


def is_ready(node, spec: NodeSpec) -> bool:
    """The node is in the graph and subscribes to its inputs (created last, so it is ready)."""
    if (spec.name, '/') not in node.get_node_names_and_namespaces():
        return False
    subscribed = {topic for topic, _ in
                  node.get_subscriber_names_and_types_by_node(spec.name, '/')}
    alternatives = [entry if isinstance(entry, tuple) else (entry,) for entry in spec.inputs]
    return all(any(topic in subscribed for topic in topics) for topics in alternatives)


def subscribed_inputs(node, specs: Sequence[NodeSpec], topics) -> List[str]:
    """The played topics that the started nodes subscribe."""
    subscribed = {topic for spec in specs for topic, _ in
                  node.get_subscriber_names_and_types_by_node(spec.name, '/')}
    return sorted(subscribed & set(topics))


def wait_until_quiet(recorder: BagRecorder, settle: float, timeout: float) -> None:
    """Until no output but the periodic /diagnostics has come for `settle` seconds."""
    deadline = time.monotonic() + timeout
    last_total, last_change = -1, time.monotonic()
    while time.monotonic() < deadline:
        total = sum(count for topic, count in recorder.counts.items()
                    if topic not in DIAGNOSTICS)
        if total != last_total:
            last_total, last_change = total, time.monotonic()
        elif time.monotonic() - last_change >= settle:
            return
        time.sleep(0.05)


def run(args: argparse.Namespace) -> Dict[str, int]:
    """Replay and return the recorded message count per topic."""
    log_dir = args.out.with_name(args.out.name + '.logs')
    outputs = {topic: msgtype for spec in args.node_specs
               for topic, msgtype in spec.outputs.items()}
    with spun_node('dec_replay') as node:
        exit_codes, counts = _play_and_record(node, args, log_dir, outputs)
    failed = {name: code for name, code in exit_codes.items() if code != 0}
    if failed:
        details = '; '.join(f'{name} exited with code {code}' for name, code in failed.items())
        raise ReplayError(f'{details}; logs in {log_dir}')
    return counts


def _play_and_record(node, args: argparse.Namespace, log_dir: Path,
                     outputs: Dict[str, str]) -> Tuple[Dict[str, int], Dict[str, int]]:
    """The nodes' exit codes, and the recorded message count per topic."""
    tracker = EchoTracker()
    processes: List[NodeProcess] = []
    recorder = player = None
    try:
        player_lockstep = {}
        if args.lockstep:
            for spec in args.node_specs:
                for topic, echoes in spec.echoes.items():
                    player_lockstep.setdefault(topic, []).extend(echoes)
        player = BagPlayer(node, args.bag, rate=args.rate,
                           lockstep=player_lockstep, tracker=tracker,
                           lockstep_timeout=args.lockstep_timeout)
        record = dict(outputs, **(player.topics if args.record_inputs else {}))
        recorder = BagRecorder(node, args.out, record, on_message=tracker.notify)
        if args.in_one_process:
            processes.append(start_stack(args.node_specs, args.params_file, log_dir))
        else:
            for spec in args.node_specs:
                params = args.params_file or [default_params_file(spec)]
                processes.append(start_node(spec, params, log_dir))
        wait_until_ready(node, processes, args.startup_timeout)
        inputs = subscribed_inputs(node, args.node_specs, player.topics)
        unmatched = player.wait_for_subscribers(args.startup_timeout, inputs)
        if unmatched:
            raise ReplayError(f'no subscriber matched {", ".join(unmatched)}')
        print(f'[replay] nodes ready: '
              f'{", ".join(s.name for p in processes for s in p.node_specs)}; '
              f'playing {args.bag}', flush=True)
        stats = player.play()
        wait_until_quiet(recorder, args.settle, args.drain_timeout)
        for topic, stamp, missing in stats.lockstep_misses:
            print(f'[replay] WARNING: no answer on {", ".join(missing)} for {topic} '
                  f'at {stamp}', file=sys.stderr)
        print(f'[replay] played {sum(stats.published.values())} messages in '
              f'{stats.duration_s:.1f} s', flush=True)
    finally:
        exit_codes = {p.spec.name: stop_node(p) for p in processes}
        if recorder is not None:
            recorder.close()
        if player is not None:
            player.close()
    return exit_codes, dict(recorder.counts)


def main(argv: Sequence[str] = None) -> int:
    args = parse_args(sys.argv[1:] if argv is None else argv)
    try:
        counts = run(args)
    except (ReplayError, NodeProcessError) as error:
        print(f'[replay] ERROR: {error}', file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print('[replay] interrupted', file=sys.stderr)
        return 130
    print(f'[replay] recorded {sum(counts.values())} messages into {args.out}')
    for topic, count in sorted(counts.items()):
        print(f'  {topic}: {count}{"" if count else "  (nothing published)"}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
