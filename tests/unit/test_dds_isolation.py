"""Private DDS domains: two claimants never share one (two test runs, pytest-xdist workers,
a shell script beside a test run), and a domain is free again once its claimant is gone."""

import os
import subprocess
import sys

from conftest import WORKSPACE
from dec_bags import dds_isolation

CLAIM = ('import sys; from pathlib import Path; from dec_bags import dds_isolation; '
         'print(dds_isolation.claim_domain(Path(sys.argv[1])), flush=True); sys.stdin.read()')


def _claimant(directory):
    """A Python process that claims a domain and holds it until its stdin closes."""
    process = subprocess.Popen([sys.executable, '-c', CLAIM, str(directory / 'dec_ros_domains')],
                               stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    return process, int(process.stdout.readline())


def test_live_claimants_get_different_domains_and_a_dead_ones_is_free_again(tmp_path):
    first, first_domain = _claimant(tmp_path)
    second, second_domain = _claimant(tmp_path)
    try:
        assert first_domain != second_domain
        first.kill()       # as a crashed test run: the kernel drops its lock
        first.wait(10)
        third, third_domain = _claimant(tmp_path)
        third.communicate('', timeout=10)
        assert third_domain == first_domain
    finally:
        for process in (first, second):
            if process.poll() is None:
                process.communicate('', timeout=10)


def test_the_shell_claims_from_the_same_locks(tmp_path):
    held, held_domain = _claimant(tmp_path)
    try:
        shell = subprocess.run(
            ['bash', '-c', f'source "{WORKSPACE}/scripts/env.sh" && dec_private_domain && '
                           'echo "$ROS_DOMAIN_ID $ROS_LOCALHOST_ONLY"'],
            capture_output=True, text=True, timeout=60, env=dict(os.environ, TMPDIR=str(tmp_path)))
        assert shell.returncode == 0, shell.stderr
        domain, localhost_only = shell.stdout.split()
        assert int(domain) != held_domain and localhost_only == '1'
    finally:
        held.communicate('', timeout=10)


def test_spare_domains_are_apart_from_the_claimed_one_and_freed_after_the_block(tmp_path):
    directory = tmp_path / 'dec_ros_domains'
    held, held_domain = _claimant(tmp_path)
    try:
        with dds_isolation.spare_domain(directory) as first, \
                dds_isolation.spare_domain(directory) as second:
            spares = {int(first['ROS_DOMAIN_ID']), int(second['ROS_DOMAIN_ID'])}
            assert len(spares) == 2 and held_domain not in spares
            assert first['ROS_LOCALHOST_ONLY'] == '1'
        with dds_isolation.spare_domain(directory) as again:
            assert int(again['ROS_DOMAIN_ID']) == min(spares)
    finally:
        held.communicate('', timeout=10)
