"""``hunting repair RUN``: a killed or damaged bag rewritten into a complete one."""

from __future__ import annotations

import argparse

from .common import add_outputs, say, write_json

NAME = "repair"
HELP = "rewrite a killed or damaged bag into a complete one"
DESCRIPTION = ("Read every recoverable message of a killed, disk-full or damaged bag and "
               "write them into a new, complete and indexed bag (summary, metadata.yaml with "
               "the right counts) that rosbags, mcap and Foxglove open, as ros2 bag reindex / "
               "mcap recover do.")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The verb's flags."""
    parser.add_argument("run", help="bag folder or .mcap file")
    parser.add_argument("-o", "--output", metavar="FOLDER",
                        help="the new bag folder (default RUN_repaired; must not exist)")
    add_outputs(parser, json_help="write the result as JSON")


def run(args: argparse.Namespace) -> int:
    """Repair, then report."""
    from ..analysis.report import repair_text
    from ..recording.repair import repair

    result = repair(args.run, args.output)
    say(args, repair_text(result))
    write_json(args, result.to_json())
    return 0
