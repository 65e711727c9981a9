"""``hunting resim RUN``: re-simulate a recording from its stored configuration."""

from __future__ import annotations

import argparse
from dataclasses import replace

from .common import add_outputs, add_set, say, write_json

NAME = "resim"
HELP = "re-simulate a recording and compare"
DESCRIPTION = ("Re-run the stored configuration with the recorded commands and print the "
               "largest deviation from the recorded states.")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The verb's flags."""
    parser.add_argument("run", help="bag folder or .mcap file")
    add_outputs(parser, json_help="write the result as JSON")
    add_set(parser)


def run(args: argparse.Namespace) -> int:
    """Load, re-simulate, then report."""
    from ..analysis.report import resimulation_text
    from ..recording.runs import load_run, resimulate

    loaded = load_run(args.run)
    if args.set:
        loaded = replace(loaded, config=loaded.config.replace(**dict(args.set)))
    result = resimulate(loaded)
    say(args, resimulation_text(result))
    write_json(args, result.to_json())
    return 0
