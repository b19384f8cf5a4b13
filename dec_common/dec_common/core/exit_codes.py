"""The exit codes of every node process, which the launch files' restart decision reads."""

STOPPED = 0          # a clean stop: Ctrl-C, SIGTERM, also during start-up
STARTUP_FAILED = 1   # bad configuration, a missing model: the message says which; a restart
                     # would fail the same way
CRASHED = 70         # an exception at run time (EX_SOFTWARE): worth a restart
