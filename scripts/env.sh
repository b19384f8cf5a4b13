# Source this file for a shell in which the nodes and tools run:  source scripts/env.sh
# (run scripts/setup.sh first). Works in bash; safe under `set -u` callers.
_dec_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [ ! -f "$_dec_root/install/setup.bash" ]; then
  echo "env.sh: the workspace is not built; run $_dec_root/scripts/setup.sh first" >&2
  return 1 2>/dev/null || exit 1
fi
_dec_nounset=0; case $- in *u*) _dec_nounset=1; set +u ;; esac   # colcon's scripts need +u

for _dec_ros in /opt/ros/*/setup.bash; do
  if [ -f "$_dec_ros" ]; then source "$_dec_ros"; break; fi
done
source "$_dec_root/.venv/bin/activate"
if [ -z "${ROS_DISTRO:-}" ]; then
  # ROS 2 from wheels: the venv is the ROS prefix.
  export AMENT_PREFIX_PATH="$VIRTUAL_ENV" CMAKE_PREFIX_PATH="$VIRTUAL_ENV"
fi
if [ -f "$_dec_root/.underlay/install/setup.bash" ]; then
  source "$_dec_root/.underlay/install/setup.bash"
fi
source "$_dec_root/install/setup.bash"
if [ -f "$_dec_root/.ros2-humble/local_setup.bash" ]; then
  # Humble's ros2 CLI and launch, installed by setup.sh on machines without a ROS install
  source "$_dec_root/.ros2-humble/local_setup.bash"
fi
# camera-rate images between processes need a large shared-memory segment (see the profile)
export FASTDDS_DEFAULT_PROFILES_FILE="${FASTDDS_DEFAULT_PROFILES_FILE:-$_dec_root/dec_common/config/fastdds_profile.xml}"
# the benchmarks under scripts/ (python -m benchmarks.NAME; the bag tools are the dec_bags package)
export PYTHONPATH="$_dec_root/scripts${PYTHONPATH:+:$PYTHONPATH}"
export DEC_WORKSPACE="$_dec_root"
# a private, localhost-only DDS domain for what this shell starts next: no other ROS graph on
# the machine or network reaches it, and it disturbs none. Claimed with a lock held by this
# shell (and what it execs) on the files dec_bags.dds_isolation uses, so two runs never share.
dec_private_domain() {
  local dir="${TMPDIR:-/tmp}/dec_ros_domains" id fd
  mkdir -p "$dir"
  for id in $(seq 100 232); do
    exec {fd}>>"$dir/$id.lock"
    if flock -n "$fd"; then
      export ROS_DOMAIN_ID=$id ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST ROS_LOCALHOST_ONLY=1
      return 0
    fi
    exec {fd}>&-
  done
  echo "dec_private_domain: every DDS domain 100-232 is claimed (locks in $dir)" >&2
  return 1
}
[ "$_dec_nounset" = 1 ] && set -u
unset _dec_root _dec_ros _dec_nounset
