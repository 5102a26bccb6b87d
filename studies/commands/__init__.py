"""Verbs of the ``r2opt`` command line, one module each (see :data:`studies.cli.COMMAND_MODULES`)."""
