"""The commands the README and docs/*.md quote are the program's: each `python -m cosim ...` of their code
blocks (and of the README's inline code) parses with the options it uses, names files that exist, and the
cheap ones run; and the smaller facts the README states about the command line."""
import importlib.metadata
import re
import shlex
import shutil

import click
import pytest
from click.testing import CliRunner

from conftest import ROOT
from cosim.catalog import CATALOG
from cosim.cli import main

COMMAND = re.compile(r"(?:\.venv/bin/)?python -m cosim (.*)")
PLACEHOLDER = re.compile(r"[A-Z][A-Z0-9_]*(\.\w+)?|\.\.\.|tcp://HOST:\d+")     # SCENARIO.yaml, X.ssp, TABLE
BROUGHT = {"vendor/ThrusterBank.fmu", "other_tool.ssp"}     # a third party's files, which the reader brings
CLONED = ("UVMS-SysID-with-EAs/",)     # a data set the reader clones (docs/validation.md)
PRODUCED = ("build/", "results/")                           # what other commands write (git-ignored)
OUTPUTS = {"out", "out_dir", "output", "dcpx_out", "fmu_dir", "extract_to", "events_json"}


def _lines(path):
    """The command lines of `path`'s code blocks (a shell line may chain commands with && or wrap them
    in eval "$(...)"), and for the README the commands of its inline code too."""
    text = path.read_text()
    blocks = re.findall(r"^```[^\n]*\n(.*?)^```", text, flags=re.S | re.M)
    lines = [line for block in blocks for line in block.replace("\\\n", " ").splitlines()]
    if path.name == "README.md":
        prose = re.sub(r"^```.*?^```", "", text, flags=re.S | re.M)
        lines += re.findall(r"`([^`\n]+)`", prose)
    for line in lines:
        line = re.sub(r'^\s*\$ ', "", line)
        line = re.sub(r'^eval "\$\((.*?)\)"', r"\1", line)
        for segment in line.split("&&"):
            match = COMMAND.fullmatch(segment.strip())
            if match:
                yield path.relative_to(ROOT), shlex.split(match.group(1), comments=True)


def quoted():
    return [found for path in [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))] for found in _lines(path)]


QUOTED = quoted()


def test_the_docs_quote_the_commands_this_test_checks():
    subcommands = {args[0] for _, args in QUOTED if not args[0].startswith("-")}
    assert len(QUOTED) >= 30 and {"run", "check", "info", "sweep", "serve", "interfaces", "plot-sweep",
                                   "export-ssp", "import-ssp", "host-env", "build"} <= subcommands


@pytest.mark.parametrize("where, args", QUOTED, ids=[f"{w}: {' '.join(a)}" for w, a in QUOTED])
def test_a_quoted_command_parses_and_names_files_that_exist(where, args):
    if args == ["--help"]:
        return
    name, rest = args[0], args[1:]
    assert name in main.commands, f"{where}: no subcommand {name!r}"
    command, path = main.commands[name], [name]
    while isinstance(command, click.Group):        # a group's subcommand (validate hinsdale)
        assert rest and rest[0] in command.commands, f"{where}: {name} has no subcommand {rest[:1]}"
        command, path, rest = command.commands[rest[0]], path + [rest[0]], rest[1:]
    help_text = CliRunner().invoke(main, path + ["--help"]).output
    for option in (a.split("=")[0] for a in rest if a.startswith("-")):
        assert re.search(rf"(^|[\s,/]){re.escape(option)}\b", help_text), f"{where}: {name} has no option {option}"
    if any(PLACEHOLDER.fullmatch(a) or a.startswith(CLONED) for a in rest):
        return                                     # a template (SCENARIO.yaml), a cloned data set: options checked
    context = command.make_context(name, list(rest))
    for param in command.params:
        value = context.params.get(param.name)
        if param.name in OUTPUTS or value is None:
            continue
        for text in value if isinstance(value, tuple) else [value]:
            text = str(text)
            if param.type.name in ("path", "file") or text.endswith((".yaml", ".fmu", ".ssp", ".csv")):
                if text not in BROUGHT and not text.startswith(PRODUCED):
                    assert (ROOT / text).exists(), f"{where}: {' '.join(args)} names {text}, which does not exist"


@pytest.mark.slow
def test_the_cheap_quoted_commands_run(tmp_path):
    """--help, info, interfaces (into temporary files), host-env and build --help, as quoted."""
    ran = set()
    for where, args in QUOTED:
        name = args[0]
        if "--help" in args or name == "host-env":
            extra = []
        elif name == "info":
            extra = ["--fmu-dir", str(tmp_path / "fmus")]
        elif name == "interfaces":
            shutil.copy(ROOT / "docs" / "controller.md", tmp_path / "controller.md")
            extra = ["--out", str(tmp_path / "interfaces.md"), "--controller-doc", str(tmp_path / "controller.md")]
        else:
            continue
        if args[-1].endswith(".fmu") and not (ROOT / args[-1]).exists():
            continue                               # a third party's FMU (BROUGHT)
        result = CliRunner().invoke(main, args + extra)
        assert result.exit_code == 0, f"{where}: {' '.join(args)}: {result.output}"
        ran.add(name)
    assert {"--help", "info", "interfaces", "host-env"} <= ran
    assert (tmp_path / "interfaces.md").read_text() == (ROOT / "docs" / "interfaces.md").read_text()
    assert (tmp_path / "controller.md").read_text() == (ROOT / "docs" / "controller.md").read_text()


def test_the_readme_lists_every_fmu_that_build_writes():
    text = (ROOT / "README.md").read_text()
    listed = re.search(r"FMUs to `build/fmus/` \(([^)]*)\)", text).group(1)
    assert [name.strip() for name in listed.split(",")] == [entry.cls for entry in CATALOG.values()]


def test_version():
    result = CliRunner().invoke(main, ["--version"])
    assert result.exit_code == 0 and result.output == f"uvms-cosim, version {importlib.metadata.version('uvms-cosim')}\n"
    assert f'version = "{importlib.metadata.version("uvms-cosim")}"' in (ROOT / "pyproject.toml").read_text()


def _variable_lines(output):
    """The variable lines of `info`: after its title, before a vehicle's lumped data (`vehicle data ...`)."""
    lines = output.splitlines()[1:]
    end = next((i for i, line in enumerate(lines) if line.startswith("vehicle data ")), len(lines))
    return lines[:end]


def test_info_lists_inputs_and_outputs_before_the_parameters(tmp_path):
    from fmus.vehicle.slave import Vehicle
    count = sum(v["causality"] == "parameter" for v in Vehicle(instance_name="t", resources=None).describe())
    fmu_dir = ["--fmu-dir", str(tmp_path)]
    short = CliRunner().invoke(main, ["info", "vehicle", *fmu_dir])
    assert short.exit_code == 0, short.output
    kinds = [line.split()[0] for line in _variable_lines(short.stdout)]
    assert kinds[0] == "input" and kinds.index("output") > kinds.index("input") and "parameter" not in kinds
    assert f"{count} parameters (--parameters lists them): m, x_G," in short.output and "M_a[1..6,1..6]" in short.output
    full = CliRunner().invoke(main, ["info", "vehicle", "--parameters", *fmu_dir])
    kinds = [line.split()[0] for line in _variable_lines(full.stdout)]
    assert kinds.count("parameter") == count > 300 and kinds == sorted(kinds, key=["input", "output", "parameter"].index)


def test_info_suggests_the_unit_meant():
    result = CliRunner().invoke(main, ["info", "vehicel"])
    assert result.exit_code == 2 and "error: unknown unit 'vehicel'" in result.output
    assert "did you mean vehicle?" in result.output and "arm_reference" in result.output
