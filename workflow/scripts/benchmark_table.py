"""Rule benchmark_table: the runs' tables in one (header once, rows by case and level),
and the same as a printed table in the log and on the terminal, with a column saying where
each quantity stands against its target (the targets the solver's aortic_turek_hron_bench
prints, from the same file), and, for FSI2 and FSI3, two more: the Featflow group's refined
value (featflow_level4.json, which says why) and where the row stands against it.

The functions take their data as arguments, so that tests can import them; the rule's
work is in main()."""

import csv
import json
import math
import sys
from pathlib import Path

# The columns of a run's table (aortic_turek_hron_bench writes them).
CASE, LEVEL, QUANTITY, VALUE, REFERENCE = 0, 1, 6, 7, 8
# Where a periodic quantity's suffix sits in a [mean, amplitude, frequency] reference triple.
PERIODIC = {"_mean": 0, "_amplitude": 1, "_frequency": 2}


def target(targets, case, quantity):
    """The largest relative error for this row, or None: its quantity's key, or a
    '*_suffix' key matching a periodic quantity (targets: targets.json)."""
    for key, value in targets["relative_error"].get(case, {}).items():
        if key == quantity or (key.startswith("*") and quantity.endswith(key[1:])):
            return value
    return None


def _float(text):
    try:
        return float(text)
    except ValueError:
        return math.nan


def verdict(targets, case, quantity, value, reference, amplitude_reference):
    """(relative error, "met (t %)" / "NOT met (t %)" or "" without a target) of one value
    against one reference. amplitude_reference: the *_amplitude reference of a *_mean row
    (None otherwise); a mean whose reference is below small_mean_fraction of it is judged
    relative to the amplitude (targets.json says why)."""
    rel, scale = (value - reference) / abs(reference), "%"
    if amplitude_reference and abs(reference) < targets["small_mean_fraction"] * abs(
        amplitude_reference
    ):
        rel, scale = (value - reference) / abs(amplitude_reference), "% of the amplitude"
    t = target(targets, case, quantity)
    if t is None:
        return rel, ""
    met = "met" if abs(rel) <= t else "NOT met"  # a NaN (failed run) is not met
    return rel, f"{met} ({100 * t:g} {scale})"


def refined_reference(refined, case, quantity):
    """(value, amplitude value of a *_mean row or None) of a periodic row in the refined
    reference (featflow_level4.json), or None where it has none."""
    for suffix, index in PERIODIC.items():
        if quantity.endswith(suffix):
            triple = refined["reference"].get(case, {}).get(quantity[: -len(suffix)])
            if triple is None:
                return None
            return triple[index], (triple[1] if suffix == "_mean" else None)
    return None


def amplitude_reference(row, rows):
    """The 2006 reference of a *_mean row's *_amplitude row (same case and level)."""
    if not row[QUANTITY].endswith("_mean"):
        return None
    name = row[QUANTITY][: -len("_mean")] + "_amplitude"
    for r in rows:
        if r[CASE] == row[CASE] and r[LEVEL] == row[LEVEL] and r[QUANTITY] == name:
            return _float(r[REFERENCE])
    return None


def printed_columns(row, rows, targets, refined):
    """The printed table's extra columns of one row: target, refined, vs refined."""
    if row[QUANTITY] == "failed":  # the solver's run stopped (its log says when and where)
        return ["run failed", "", ""]
    case, quantity, value = row[CASE], row[QUANTITY], _float(row[VALUE])
    _, against_2006 = verdict(
        targets, case, quantity, value, _float(row[REFERENCE]), amplitude_reference(row, rows)
    )
    ref = refined_reference(refined, case, quantity)
    if ref is None:
        return [against_2006, "", ""]
    rel, against_refined = verdict(targets, case, quantity, value, ref[0], ref[1])
    return [against_2006, f"{ref[0]:g}", f"{100 * rel:+.2f} % {against_refined}".strip()]


def read_runs(paths):
    """The runs' rows, sorted by case, level and quantity, and their common header."""
    header, rows = None, []
    for path in paths:
        with open(path, newline="") as f:
            reader = csv.reader(f)
            run_header = next(reader)
            if header is None:
                header = run_header
            elif run_header != header:
                sys.exit(f"{path}: columns {run_header} differ from {header}")
            rows += list(reader)
    rows.sort(key=lambda r: (r[CASE], int(r[LEVEL]), r[QUANTITY]))
    return header, rows


def main(snakemake):
    targets = json.loads(Path(snakemake.input.targets).read_text())
    refined = json.loads(Path(snakemake.input.refined).read_text())
    header, rows = read_runs(snakemake.input.runs)
    tmp = Path(snakemake.output[0] + ".tmp")
    with tmp.open("w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(header)
        writer.writerows(rows)
    tmp.rename(snakemake.output[0])

    printed_header = header + ["target", "refined", "vs refined"]
    printed = [r + printed_columns(r, rows, targets, refined) for r in rows]
    widths = [
        max(len(printed_header[i]), *(len(r[i]) for r in printed))
        for i in range(len(printed_header))
    ]
    lines = ["  ".join(h.ljust(w) for h, w in zip(printed_header, widths)).rstrip()]
    lines += ["  ".join(v.ljust(w) for v, w in zip(r, widths)).rstrip() for r in printed]
    text = (
        "Turek-Hron benchmarks (displacements in mm, forces in N/m, frequencies in Hz, dt in s,"
        " wall_s in s; reference: Turek & Hron 2006; refined: Featflow level 4)\n"
        + "\n".join(lines)
        + "\n"
    )
    Path(snakemake.log[0]).write_text(text)
    sys.stderr.write(text)


if "snakemake" in globals():
    main(globals()["snakemake"])
