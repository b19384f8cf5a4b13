"""Start workspace nodes as processes and stop them cleanly."""

import os
import signal
import subprocess
from dataclasses import dataclass
from pathlib import Path
from typing import List, Optional, Sequence, Tuple

from ament_index_python.packages import PackageNotFoundError, get_package_prefix

from launch_all.core.nodes import LAUNCH_ALL, NodeSpec


class NodeProcessError(RuntimeError):
    pass


@dataclass
class NodeProcess:
    spec: NodeSpec
    popen: subprocess.Popen
    log_path: Path
    # the nodes it runs, when several run in one process (launch_all)
    members: Tuple[NodeSpec, ...] = ()

    @property
    def node_specs(self) -> Tuple[NodeSpec, ...]:
        return self.members or (self.spec,)

    def log_tail(self, lines: int = 20) -> str:
        try:
            return '\n'.join(self.log_path.read_text(errors='replace').splitlines()[-lines:])
        except OSError:
            return ''


def executable_path(spec: NodeSpec) -> Path:
    try:
        prefix = Path(get_package_prefix(spec.package))
    except PackageNotFoundError:
        raise NodeProcessError(
            f"package '{spec.package}' is not built or not sourced: run scripts/setup.sh, "
            f"then source scripts/env.sh") from None
    path = prefix / 'lib' / spec.package / spec.executable
    if not path.exists():
        raise NodeProcessError(f'{path} does not exist: run scripts/setup.sh')
    return path


def default_params_file(spec: NodeSpec) -> Path:
    return Path(get_package_prefix(spec.package)) / 'share' / spec.package / 'config' / \
        spec.config_file


def start_node(spec: NodeSpec, params_files: Sequence[Path], log_dir: Path,
               extra_args: Optional[List[str]] = None) -> NodeProcess:
    """Start `spec` with every params file (node-name keys pick each node's group)."""
    command = [str(executable_path(spec)), '--ros-args', '-r', f'__node:={spec.name}']
    for params_file in params_files:
        command += ['--params-file', str(params_file)]
    return _start(spec, command + (extra_args or []), log_dir)


def start_stack(specs: Sequence[NodeSpec], params_files: Sequence[Path],
                log_dir: Path) -> NodeProcess:
    """Start `specs` in one launch_all process, every params file given to every node (as
    start_node does; default: each node's package configuration)."""
    command = [str(executable_path(LAUNCH_ALL)), '--nodes', ','.join(s.name for s in specs)]
    for option in ('--person-params', '--face-params', '--speech-params'):
        command += [item for path in params_files for item in (option, str(path))]
    return _start(LAUNCH_ALL, command, log_dir, members=tuple(specs))


def _start(spec: NodeSpec, command: List[str], log_dir: Path,
           members: Tuple[NodeSpec, ...] = ()) -> NodeProcess:
    log_dir.mkdir(parents=True, exist_ok=True)
    log_path = log_dir / f'{spec.name}.log'
    with open(log_path, 'wb') as log:
        env = dict(os.environ, PYTHONUNBUFFERED='1')
        # its own session, so a Ctrl-C in the terminal reaches it only through stop_node
        popen = subprocess.Popen(command, stdout=log, stderr=subprocess.STDOUT, env=env,
                                 start_new_session=True)
    return NodeProcess(spec, popen, log_path, members)


def interrupt(popen: subprocess.Popen, timeout: float = 10.0) -> int:
    """SIGINT, then SIGKILL after `timeout`; return the exit code (-9 when killed)."""
    if popen.poll() is None:
        popen.send_signal(signal.SIGINT)
        try:
            popen.wait(timeout)
        except subprocess.TimeoutExpired:
            popen.kill()
            popen.wait()
    return popen.returncode


def stop_node(process: NodeProcess, timeout: float = 10.0) -> int:
    """interrupt() of the node's process."""
    return interrupt(process.popen, timeout)
