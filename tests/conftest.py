"""Settings every test process needs before any test module imports its libraries."""

import os

# The local Ray runtime of the suite tests talks to nothing but this machine's loopback. By
# default Ray advertises (and connects to) the machine's outward address even for a one-machine
# runtime; this flag, read when ray is first imported, makes it use 127.0.0.1. Usage statistics
# off: Ray would report them. (The cloud-metadata probe of Ray's dashboard is handled by the Ray
# suite test itself, tests/experiments/test_suite.py.)
os.environ.setdefault("RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER", "0")
os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
