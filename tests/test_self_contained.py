"""The repository carries all of its data: no tracked file names a path outside it, an
environment variable that would point there, or a document it does not hold. A clone with no
folder beside it must build, run and test as it is (the Turek-Hron values, for one, live in
solver/cases/turek_hron/ with their citation)."""

from __future__ import annotations

import json
import re
import subprocess

from conftest import ROOT, TUREK_HRON_CASES

# A relative path that climbs out of a folder: "../x/y".
CLIMBING = re.compile(r"(?:\.\./)+[\w.-]+(?:/[\w.-]+)*")
# Absolute paths of a particular machine or user, and documents kept outside the repository.
FOREIGN = [
    (re.compile(r"(?<![\w.])/(?:work|home|root|Users|mnt|scratch)/[\w.-]+"), "a machine's path"),
    # spelled in parts, so that this file does not name what it looks for
    (re.compile("AORTIC_" + "SHARED" + r"|\bshared" + "/reference\\b"), "the reference data kept outside"),
    (re.compile(r"\bSPEC(?:\.md| ?§| \d)|\bDESIGN\.md\b"), "a document outside the repository"),
]


def tracked_files():
    listing = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True,
                             check=True).stdout.decode()
    return [ROOT / name for name in listing.split("\0") if name]


def inside(path) -> bool:
    try:
        path.resolve().relative_to(ROOT)
        return True
    except ValueError:
        return False


def offences(path):
    """(line number, text, why) of every reference out of the repository in one file."""
    try:
        text = path.read_text()
    except UnicodeDecodeError:
        return []
    found = []
    for number, line in enumerate(text.splitlines(), 1):
        for pattern, why in FOREIGN:
            if pattern.search(line):
                found.append((number, line.strip(), why))
        # relative to the file's folder (a Snakemake rule's script:, CMake) or to the
        # repository's root (the config, commands run from it): either must name a file
        # or folder of the repository
        for match in CLIMBING.finditer(line):
            rel = match.group(0)
            targets = [path.parent / rel, ROOT / rel]
            if not any(inside(t) and t.exists() for t in targets):
                found.append((number, line.strip(), f"'{rel}' is no path of the repository"))
    return found


def test_no_tracked_file_names_a_path_outside_the_repository():
    bad = [f"{p.relative_to(ROOT)}:{n}: {why}: {line}"
           for p in tracked_files() if p.name != "test_self_contained.py"  # its samples
           for n, line, why in offences(p)]
    assert not bad, "\n".join(bad)


def test_the_check_finds_what_it_is_for(tmp_path):
    """The test above can fail: each kind of reference it looks for is found in a file."""
    sample = tmp_path / "sample.yaml"
    sample.write_text("reference: ../" + "shared/reference/turek_hron_2006.json\n"
                      "mesh: /work/main/results/mesh.msh\n"
                      "# the model of SPEC §1\n"
                      "ok: solver/cases/turek_hron/targets.json\n")
    found = offences(sample)
    assert [n for n, _, _ in found].count(1) >= 2  # climbing out, and the outside data
    assert {n for n, _, _ in found} == {1, 2, 3}


def test_the_reference_values_carry_their_citation():
    for name in ("turek_hron_2006.json", "featflow_level4.json"):
        data = json.loads((TUREK_HRON_CASES / name).read_text())
        assert "source" in data and len(data["source"]) > 40, name
        assert data["reference"], name
    assert "doi 10.1007/3-540-34596-5_15" in json.loads(
        (TUREK_HRON_CASES / "turek_hron_2006.json").read_text())["source"]
