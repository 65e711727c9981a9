"""``hunting info RUN``: what a recording holds and what it lost."""

from __future__ import annotations

import argparse

from .common import add_outputs, say, write_json

NAME = "info"
HELP = "topics, counts, duration, configuration and damage of a recording"
DESCRIPTION = ("Read a recording (bag folder or .mcap) with the crash-tolerant reader; report "
               "what it holds and what was lost.")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The verb's flags."""
    parser.add_argument("run", help="bag folder or .mcap file")
    add_outputs(parser, json_help="write the result as JSON")


def run(args: argparse.Namespace) -> int:
    """Read the recording, then report."""
    from ..analysis.report import info_text
    from ..recording.reader import info

    result = info(args.run)
    say(args, info_text(result, args.run))
    write_json(args, result.to_json())
    return 0
