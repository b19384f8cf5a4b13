"""Where the workspace sources are: the bag tools read message definitions, scenes' assets and
the shared real data beside the checkout. env.sh exports DEC_WORKSPACE; without it, the
source tree this package was built from (a symlink install)."""

import os
from pathlib import Path

WORKSPACE = Path(os.environ.get('DEC_WORKSPACE') or Path(__file__).resolve().parents[2])
