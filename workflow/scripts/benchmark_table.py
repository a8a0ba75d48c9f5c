"""The benchmark table: the runs' tables in one (header once, rows by case, level and
quantity), printed to the log and the terminal. Each row carries its verdict from the run
that wrote it (aortic_turek_hron_bench judges by solver/include/aortic/benchmark_verdict.h,
the one place the rule is written); this script only gathers and prints.

    rule benchmark_table     (script:) gathers the runs into results/benchmarks/turek_hron.csv
    python benchmark_table.py check TABLE
                             prints the rows that miss their target and exits with 4 if any
                             does (the `benchmarks` target's last job), else 0
"""

import csv
import math
import sys
from pathlib import Path

from postprocess.benchmarks import COLUMNS, missed, read_benchmark_table

HEADING = ("Turek-Hron benchmarks (displacements in mm, forces in N/m, frequencies in Hz, dt in s,"
           " wall_s in s; errors relative to the Turek & Hron 2006 values and to the refined"
           " Featflow level-4 values; verdict against the target of solver/cases/turek_hron/"
           "targets.json)")
PRINTED = ["case", "level", "dofs", "dt", "wall_s", "newton_steps", "quantity", "value",
           "reference", "rel_error", "refined", "rel_error_refined", "verdict"]


def read_runs(paths):
    """The runs' rows (dicts of strings), sorted by case, level and quantity."""
    rows = []
    for path in paths:
        with open(path, newline="") as f:
            reader = csv.DictReader(f)
            if reader.fieldnames != COLUMNS:
                sys.exit(f"{path}: columns {reader.fieldnames} differ from {COLUMNS} (written by"
                         f" another version of aortic_turek_hron_bench? remove it and run the"
                         f" benchmarks again)")
            rows += list(reader)
    rows.sort(key=lambda r: (r["case"], int(r["level"]), r["quantity"]))
    return rows


def _percent(text):
    x = float(text)
    return "" if math.isnan(x) else f"{100 * x:+.2f} %"


def printed_table(rows):
    """The table as text: one line per row, columns aligned."""
    cells = [[r[c] for c in PRINTED[:9]] + [_percent(r["rel_error"]), r["refined"].replace("nan", ""),
              _percent(r["rel_error_refined"]), r["verdict_text"]] for r in rows]
    widths = [max(len(PRINTED[i]), *(len(c[i]) for c in cells)) for i in range(len(PRINTED))]
    lines = ["  ".join(h.ljust(w) for h, w in zip(PRINTED, widths)).rstrip()]
    lines += ["  ".join(v.ljust(w) for v, w in zip(c, widths)).rstrip() for c in cells]
    return HEADING + "\n" + "\n".join(lines) + "\n"


def check(table) -> int:
    """4 and the rows that miss their target, or 0 when every target is met."""
    rows = read_benchmark_table(table)
    misses = [r for r in rows if missed(r)]
    for r in misses:
        print(f"{r['case']} level {int(r['level'])} {r['quantity']}: {r['verdict']}"
              + (f" (error {100 * r['judged_error']:+.2f} % against the {r['judged_against']}"
                 f" value, target {100 * r['target']:g} %)" if r["verdict"] == "NOT met" else ""),
              file=sys.stderr)
    if misses:
        print(f"{len(misses)} benchmark target(s) NOT met ({table})", file=sys.stderr)
        return 4
    print(f"every benchmark target met ({table}: {len(rows)} rows)")
    return 0


def main(snakemake):
    rows = read_runs(snakemake.input.runs)
    output = Path(snakemake.output[0])
    tmp = output.with_name(output.name + ".tmp")
    with tmp.open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=COLUMNS)
        writer.writeheader()
        writer.writerows(rows)
    tmp.rename(output)
    text = printed_table(rows)
    Path(snakemake.log[0]).write_text(text)
    sys.stderr.write(text)


if "snakemake" in globals():
    main(globals()["snakemake"])
elif __name__ == "__main__":
    if len(sys.argv) != 3 or sys.argv[1] != "check":
        sys.exit(__doc__)
    sys.exit(check(sys.argv[2]))
