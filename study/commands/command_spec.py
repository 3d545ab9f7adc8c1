"""One ``sari`` command: its name, its help line, its arguments and its handler.

Each module of :mod:`study.commands` defines its commands' arguments beside
their handlers and lists them as :class:`Command` values; :mod:`study.cli`
registers them in the order ``sari --help`` lists them.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from typing import NamedTuple


class Command(NamedTuple):
    """A ``sari`` command.

    Attributes:
        name: What follows ``sari`` on the command line.
        help: The line ``sari --help`` shows.
        arguments: Adds the command's arguments to its parser.
        run: The handler: takes the parsed arguments, returns the exit status.
    """

    name: str
    help: str
    arguments: Callable[[argparse.ArgumentParser], None]
    run: Callable[[argparse.Namespace], int]
