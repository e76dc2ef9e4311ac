"""``modarm study STUDY``: studies of the paper's claims, one sub-command per study.

Each study is a command module of :mod:`modarm.commands._studies` (as
:mod:`modarm.commands._cli` describes); adding one is adding a module and its line in
:data:`STUDIES`.
"""

from __future__ import annotations

import argparse

from modarm.commands._cli import add_subcommands, run_subcommand
from modarm.commands._studies import attenuation, deploy, robustness

NAME = "study"
HELP = "studies of the paper's claims (attenuation, robustness, deploy)"

STUDIES = (attenuation, robustness, deploy)
"""The study modules, in help order."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_subcommands(parser, STUDIES, dest="study", metavar="STUDY", help="the study to run")


def run(args: argparse.Namespace) -> int:
    return run_subcommand(args, "study")
