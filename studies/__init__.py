"""studies: comparative studies, CSV tables, PNG figures and the ``r2opt`` command line."""

import logging

logging.getLogger(__name__).addHandler(logging.NullHandler())
