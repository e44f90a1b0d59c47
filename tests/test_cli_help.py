"""The command line as a newcomer meets it: every option explains itself, defaults are stated, and bad
input is refused with one line naming the parameter."""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

import pytest

from deltagas import cli

ROOT = Path(__file__).resolve().parents[1]


def _options(parser, prefix=("deltagas",)):
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield from _options(sub, (*prefix, name))
        elif action.help != argparse.SUPPRESS and not isinstance(action, (argparse._HelpAction,
                                                                          argparse._VersionAction)):
            yield " ".join(prefix), action


def _subcommands(parser, prefix=()):
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield (*prefix, name)
                yield from _subcommands(sub, (*prefix, name))


def test_every_option_has_help_and_states_its_default():
    undocumented, silent = [], []
    for where, action in _options(cli.build_parser()):
        name = "/".join(action.option_strings) or action.dest
        if not action.help:
            undocumented.append(f"{where} {name}")
        elif (action.option_strings and not action.required and action.default not in (None, False)
              and "default" not in action.help):
            silent.append(f"{where} {name} (default {action.default!r})")
    assert not undocumented, "options without help: " + ", ".join(undocumented)
    assert not silent, "options whose help does not state the default: " + ", ".join(silent)


def test_every_subcommand_has_a_help_page(capsys):
    commands = list(_subcommands(cli.build_parser()))
    assert {("steady",), ("dsmc", "steady"), ("md", "viscosity"), ("hydro", "run"), ("validate",)} <= set(commands)
    for command in commands:
        with pytest.raises(SystemExit) as exc:
            cli.main([*command, "--help"])
        assert exc.value.code == 0, command
        assert "usage: deltagas " + " ".join(command) in capsys.readouterr().out


@pytest.mark.parametrize("argv, names", [
    (["reproduce", "--formats", "png,xyz", "--out", "{tmp}"], "formats: 'xyz'"),
    (["modes", "--alpha", "0.9", "--k-max", "-1"], "k_max"),
    (["modes", "--alpha", "0.9", "--nk", "1"], "nk"),
    (["sweep", str(ROOT / "examples" / "sweep_dsmc_steady.toml"), "--workers", "0", "--store", "{tmp}"], "--workers"),
    (["md", "viscosity", "--alpha", "0.9", "--phi", "0.1", "--n", "100", "--modes", "1", "x"], "modes"),
    (["dsmc", "figure", "--formats", "jpeg,tex", "--out-dir", "{tmp}"], "formats: 'tex'"),
])
def test_bad_input_is_refused_naming_the_parameter(argv, names, tmp_path, capsys):
    rc = cli.main([a.replace("{tmp}", str(tmp_path / "out")) for a in argv])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1 and names in err, err
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").rglob("*.png"))  # refused before work


def test_a_closed_pipe_ends_quietly():
    """``deltagas ... | head``: the reader goes away; no traceback, exit status 0."""
    code = ("from deltagas import cli\n"
            "def gone(args):\n    raise BrokenPipeError\n"
            "cli.cmd_steady = gone\n"
            "raise SystemExit(cli.main(['steady', '--alpha', '0.9']))\n")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 0 and proc.stderr == "", proc.stderr
