"""Rule benchmark_table: the runs' tables in one (header once, rows by case and level),
and the same as a printed table in the log and on the terminal."""

import csv
import sys
from pathlib import Path

snakemake = globals()["snakemake"]
header, rows = None, []
for path in snakemake.input:
    with open(path, newline="") as f:
        reader = csv.reader(f)
        run_header = next(reader)
        if header is None:
            header = run_header
        elif run_header != header:
            sys.exit(f"{path}: columns {run_header} differ from {header}")
        rows += list(reader)
rows.sort(key=lambda r: (r[0], int(r[1]), r[6]))
tmp = Path(snakemake.output[0] + ".tmp")
with tmp.open("w", newline="") as f:
    writer = csv.writer(f)
    writer.writerow(header)
    writer.writerows(rows)
tmp.rename(snakemake.output[0])

widths = [max(len(header[i]), *(len(r[i]) for r in rows)) for i in range(len(header))]
lines = ["  ".join(h.ljust(w) for h, w in zip(header, widths))]
lines += ["  ".join(v.ljust(w) for v, w in zip(r, widths)) for r in rows]
text = "Turek-Hron benchmarks (displacements in mm, forces in N/m, frequencies in Hz)\n" + "\n".join(lines) + "\n"
Path(snakemake.log[0]).write_text(text)
sys.stderr.write(text)
