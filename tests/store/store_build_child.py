"""Child process of the kill-and-resume test: a slow 16-cell build into a journal (killed by the test)."""

import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

from store_helpers import build_settings, small_settings  # noqa: E402

from store import build_store  # noqa: E402

journal = sys.argv[1]
build_store(
    16, "time", small_settings(), seed=3, workers=0, journal=journal,
    progress=lambda done, total: time.sleep(0.05),
    settings=build_settings(batch_size=2),
)  # fmt: skip
