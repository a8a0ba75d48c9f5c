"""What the workflow offers, one line each: the cases of config/cases/, the sweeps (with
what they vary and how many points) and the targets a user asks for (with what they make
and how long they take).

    .venv/bin/python workflow/scripts/list_targets.py        (make list)

Everything comes from where the workflow itself reads it: the case files' own first
comment line, and the Snakefile loaded through Snakemake's API, so that the sweeps are the
workflow's (config.yaml's sweeps, the convergence study, every stability map, their points
counted as the workflow builds them) and the targets are its rules with their docstrings.
The manual's reference (docs/_ext/reference.py) reuses these functions for its targets
page.
"""

from __future__ import annotations

import contextlib
import io
import os
import re
import sys
from dataclasses import dataclass, field
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[2]
CASE_DIR = ROOT / "config" / "cases"
# A target's docstring ends with how long it takes, after this word (e.g. "Duration: about
# 10 min on 2 cores."): written once there, shown by snakemake --list-rules, make list and
# the manual.
DURATION = re.compile(r"Duration:\s*(?P<text>.+?)\s*(?:\n\s*\n|\Z)", re.S)


@dataclass(frozen=True)
class Case:
    name: str
    description: str  # the case file's first comment line


@dataclass(frozen=True)
class Sweep:
    name: str
    base: str  # the case it starts from
    vary: dict  # dotted entry -> its values
    points: int  # runs, as the workflow builds them (a study of two series shares one)
    place: str  # where config/config.yaml defines it (sweeps.<name>, stress.maps.<map>)


@dataclass(frozen=True)
class Target:
    name: str
    docstring: str
    # what it makes: its outputs, or its inputs for a target without outputs (all, paper)
    files: list = field(default_factory=list)
    default: bool = False  # the target of a plain `snakemake`

    @property
    def summary(self) -> str:
        """The docstring's first line: a target's docstring starts with one line that says
        what it makes."""
        return self.docstring.strip().splitlines()[0].strip() if self.docstring.strip() else ""

    @property
    def duration(self) -> str:
        """How long it takes, as its docstring says ("" if it does not)."""
        match = DURATION.search(self.docstring)
        return " ".join(match["text"].split()) if match else ""

    @property
    def description(self) -> str:
        """The docstring without its summary line and its duration, in one paragraph."""
        text = DURATION.sub("", self.docstring.strip())
        lines = text.splitlines()[1:]
        return " ".join(" ".join(lines).split())


def first_comment(path: Path) -> str:
    """What a case file says it is: the head of its leading comment's first sentence, up
    to the first colon outside parentheses (the case files start "The paper's dissection
    case: Schussnig, ..."), so that it fits one line."""
    lines = []
    for line in path.read_text().splitlines():
        if not line.startswith("#") or not line.lstrip("#").strip():
            break
        lines.append(line.lstrip("#").strip())
    text = " ".join(lines)
    depth = 0
    for i, c in enumerate(text):
        depth += {"(": 1, ")": -1}.get(c, 0)
        # a sentence ends at a full stop before a space (not in "10.1002" or "pamm.2019")
        if depth == 0 and (c == ":" or c == "." and text[i + 1:i + 2] in (" ", "")):
            return text[:i]
    return text


def cases() -> list[Case]:
    return [Case(p.stem, first_comment(p)) for p in sorted(CASE_DIR.glob("*.yaml"))]


@contextlib.contextmanager
def _quiet():
    """Snakemake's messages on loading (its profile, warnings) are no part of a listing."""
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        yield


@dataclass(frozen=True)
class Workflow:
    targets: list[Target]
    sweeps: list[Sweep]
    config: dict
    # rules without wildcards that only feed a target (benchmark_table): Snakemake lists
    # them as target rules too, and they can be asked for, but a target makes them
    intermediate: list[str] = field(default_factory=list)


def load_workflow() -> Workflow:
    """The Snakefile as Snakemake loads it: its target rules and its sweeps.

    A target is what a user asks for by name: a rule without wildcards (Snakemake's own
    --list-target-rules) whose outputs no other rule takes as input (so benchmark_table,
    which only feeds benchmarks, is not one)."""
    from snakemake.api import SnakemakeApi
    from snakemake.settings.enums import Quietness
    from snakemake.settings.types import OutputSettings, ResourceSettings

    cwd = os.getcwd()
    try:
        with _quiet(), SnakemakeApi(OutputSettings(quiet={Quietness.ALL})) as api:
            # cores: rules whose threads are a share of all cores need a number to load
            api_workflow = api.workflow(resource_settings=ResourceSettings(cores=1),
                                        snakefile=ROOT / "Snakefile", workdir=ROOT)
            workflow = api_workflow._workflow
            rules = list(workflow.rules)
            wanted = {str(f) for r in rules for f in r.input if isinstance(f, str)}
            targets, intermediate = [], []
            for rule in rules:
                if rule.has_wildcards():
                    continue
                if any(str(f) in wanted for f in rule.output):
                    intermediate.append(rule.name)
                    continue
                made = [str(f) for f in rule.output] or [
                    str(f) for f in rule.input if isinstance(f, str)]
                targets.append(Target(rule.name, rule.docstring or "", made,
                                      rule.name == workflow.default_target))
            g = workflow.globals
            sweeps = [Sweep(name, d["base"], dict(d["vary"]), len(g["SWEEPS"][name]),
                            g["SWEEP_PLACES"].get(name, f"sweeps.{name}"))
                      for name, d in g["SWEEP_DEFINITIONS"].items()]
            config = dict(workflow.config)
    finally:
        os.chdir(cwd)
    # the default target first, then the others as the Snakefile defines them
    targets.sort(key=lambda t: not t.default)
    return Workflow(targets, sweeps, config, intermediate)


def make_shortcuts(makefile: Path = ROOT / "Makefile") -> dict[str, str]:
    """target rule -> the make target that runs it (make run: the default target). Read
    from the Makefile's recipes: a recipe line that calls snakemake names its targets after
    its options (after a lone --, if it has one), none for the default target."""
    shortcuts = {}
    current = None
    for line in makefile.read_text().splitlines():
        match = re.match(r"^([A-Za-z0-9_.-]+):(?!=)", line)
        if match:
            current = match[1]
            continue
        if not line.startswith("\t") or current is None or "snakemake" not in line.split():
            continue
        words = line.split()
        after = words[words.index("snakemake") + 1:]
        if "--" in after:
            names = after[after.index("--") + 1:]
        else:
            # options and their values (--set-threads solve=1, -c2) are no targets
            names = [w for w in after if not w.startswith("-") and "=" not in w
                     and not w.startswith("$")]
        for name in names or ["<default>"]:
            shortcuts.setdefault(name, current)
    return shortcuts


def sweep_line(s: Sweep) -> str:
    varied = " x ".join(f"{entry} ({len(values)})" for entry, values in s.vary.items())
    return f"{s.name}: {s.points} points of {s.base}, varying {varied} [{s.place}]"


def target_line(t: Target, shortcuts: dict[str, str]) -> str:
    make = shortcuts.get("<default>" if t.default else t.name)
    how = f"make {make}, " if make else ""
    head = f"snakemake {t.name}" if not t.default else f"snakemake ({t.name})"
    duration = f" Duration: {t.duration}" if t.duration else ""
    return f"{head} [{how}{'default' if t.default else 'target'}]: {t.summary}{duration}"


def main() -> int:
    workflow = load_workflow()
    shortcuts = make_shortcuts()
    print("Cases (config/cases/, run one: snakemake results/<case>/timeseries.nc):")
    for case in cases():
        print(f"  case {case.name}: {case.description}")
    print("Sweeps (snakemake results/sweeps/<sweep>/sweep.nc):")
    for sweep in workflow.sweeps:
        print(f"  sweep {sweep_line(sweep)}")
    print("Targets:")
    for target in workflow.targets:
        print(f"  {target_line(target, shortcuts)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
