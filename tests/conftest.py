"""Suite-wide settings.

A compiled-build test compiles in the foreground (``ARMSWING_BACKGROUND_COMPILE=0``,
inherited by the CLIs the tests run): no compiler outlives the suite.
"""

import os

os.environ["ARMSWING_BACKGROUND_COMPILE"] = "0"
