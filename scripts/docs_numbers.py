#!/usr/bin/env python3
"""Writes the measured numbers of README.md and docs/reproduce.md from stored runs.

Every number those files quote from a run sits between two markers,

    <!-- numbers: NAME -->
    ...generated...
    <!-- /numbers -->

and is written by this script from `eqbench report` JSON files and the timing.json files that
scripts/run_tables.sh leaves in each run folder; nothing between the markers is edited by hand.

NAME is one of
    table PROFILE/TABLE_ID [notime]   one table of a report (its rows, our numbers beside the paper's);
                                      `notime` leaves out the time columns (what a rerun reproduces)
    generalization PROFILE/TABLE_ID   the training-unit vs held-out rows of that table
    costs PROFILE                     wall and CPU time of every table run at that profile
    provenance PROFILE                the commit, date and machine of the profile's runs
    file PROFILE/PATH                 a Markdown file a command wrote under results/PROFILE (e.g.
                                      Table III's runs/table3_encoders/table3.md), without its title and
                                      its "## Plots" section;
                                      any other file as a text block (e.g. runs/TABLE/data-info.txt)

Usage:
    scripts/docs_numbers.py write [--results DIR] FILE...     fill every marker of FILEs (default
                                                               README.md docs/reproduce.md)
    scripts/docs_numbers.py check --results DIR --block NAME FILE
                                                               exit 1 (with a diff) when FILE's block
                                                               NAME differs from DIR's reports
"""

import argparse
import difflib
import glob
import json
import os
import re
import sys

MARKER = re.compile(r"<!-- numbers: (?P<name>[^>]*?) -->\n(?P<body>.*?)<!-- /numbers -->", re.S)


NOT_RUN = "*(not run yet: `scripts/run_tables.sh` writes this block's run, then `scripts/docs_numbers.py write`)*\n"


class Missing(Exception):
    """A block's stored run does not exist (yet)."""


def number(value, decimals):
    if value is None:
        return "—"
    return f"{value:.{decimals}f}"


def load_reports(results, profile):
    """Every report JSON of results/PROFILE/tables, by table id."""
    tables, rows = {}, {}
    for path in sorted(glob.glob(os.path.join(results, profile, "tables", "*.json"))):
        with open(path, encoding="utf-8") as f:
            try:
                document = json.load(f)
            except json.JSONDecodeError as error:
                raise SystemExit(f"docs_numbers.py: error: {path}: not JSON ({error})")
        if document.get("format") != "eqbench-report/1":
            continue
        for table in document["tables"]:
            tables[table["id"]] = dict(table, experiment=document["experiment"], provenance=document["provenance"])
        for row in document["rows"]:
            rows.setdefault(row["table"], []).append(row)
    return tables, rows


def load_timings(results, profile):
    """Every run's timing.json of results/PROFILE/runs; Missing when there is none."""
    timings = []
    for path in sorted(glob.glob(os.path.join(results, profile, "runs", "*", "timing.json"))):
        with open(path, encoding="utf-8") as f:
            timings.append(json.load(f))
    if not timings:
        raise Missing(f"no timing.json under {results}/{profile}/runs")
    return timings


def load_table(results, profile, table_id):
    """One table of the profile's reports and its rows; Missing when no report has it."""
    tables, rows = load_reports(results, profile)
    if table_id not in tables:
        raise Missing(f"no report of table {table_id} in {results}/{profile}/tables")
    return tables[table_id], rows.get(table_id, [])


def minutes(seconds):
    seconds = round(float(seconds))  # whole seconds first: 119.6 s is 2 min 00 s, never 1 min 60 s
    if seconds < 60:
        return f"{seconds} s"
    return f"{seconds // 60} min {seconds % 60:02d} s"


def render_table(results, profile, table_id, with_time):
    table, rows = load_table(results, profile, table_id)
    headers = ["Method", "Objective", "Mean (%)", "Worst-10% (%)", "Std (%)"]
    if with_time:
        headers += ["Time (µs)", "Rel. time"]
    headers += ["Rank", "P(rank kept)"]
    # The [report] columns, but not those the fixed columns already show (Tables IV-IX list Mean again).
    extra = [(spec, header, decimals)
             for spec, header, decimals in zip(table.get("columns", []), table.get("column_headers", []),
                                               table.get("column_decimals", []))
             if header not in headers]
    headers += [header for _, header, _ in extra]
    headers += ["Windows", "Failed", "Paper mean (%)", "Paper worst-10% (%)"]
    lines = ["| " + " | ".join(headers) + " |",
             "|---|---|" + "---:|" * (len(headers) - 2)]
    for row in rows:
        label = row["method"] + (" (baseline)" if row["baseline"] else "")
        cells = [label, row.get("objective") or "—", number(row["mean"], 2), number(row["worst10"], 2),
                 number(row["std"], 2)]
        if with_time:
            cells += [number(row["time_us"], 1), "—" if row["rel_time"] is None else number(row["rel_time"], 2) + "×"]
        cells += ["—" if row["rank"] is None else str(row["rank"]), number(row["rank_kept"], 2)]
        for spec, _, decimals in extra:
            cells.append(number(row["columns"].get(spec), decimals))
        reference = row.get("reference") or {}
        cells += [str(row["n_windows"]), str(row["n_failed"]), number(reference.get("mean"), 1),
                  number(reference.get("worst10"), 1)]
        lines.append("| " + " | ".join(cells) + " |")
    title = f"**{table['title']}** (`{table_id}`, {profile} profile; paper columns: {table['reference_source'] or '—'})"
    return title + "\n\n" + "\n".join(lines) + "\n"


def render_generalization(results, profile, table_id):
    rows = load_table(results, profile, table_id)[0].get("generalization", [])
    if not rows:
        return "(no learning row in this table)\n"
    lines = ["| Method | Training units, unseen windows (%) | Held-out units (%) | Gap (pp) | Epochs to 95 % | Training windows |",
             "|---|---:|---:|---:|---:|---:|"]
    for g in rows:
        lines.append(f"| {g['method']} | {number(g['train_mean'], 2)} | {number(g['heldout_mean'], 2)} | "
                     f"{number(g['gap'], 2)} | {number(g['epochs_to_95'], 1)} | {number(g['training_windows'], 0)} |")
    return "\n".join(lines) + "\n"


def render_costs(results, profile):
    timings = load_timings(results, profile)
    lines = ["| table | wall | CPU (eqbench and its workers) | `--jobs` | load average at start → end | resumed |",
             "|---|---:|---:|---:|---|---|"]
    for t in timings:
        lines.append(f"| `{t['table']}` | {minutes(t['wall_s'])} | {minutes(t['cpu_s'])} | {t['jobs']} | "
                     f"{t['load_start']} → {t['load_end']} | {'yes (the time of the resume only)' if t['resumed'] else 'no'} |")
    text = "\n".join(lines) + "\n"
    # Tables I + II have a wall-time bound together (docs/experiments.md, "Profiles"): their sum, and
    # the CPU time over the cores, which is what the wall time would be on idle cores kept busy.
    pair = [t for t in timings if t["table"] in ("table1_dfe", "table2_ctle_dfe")]
    if len(pair) == 2:
        wall = sum(float(t["wall_s"]) for t in pair)
        cpu = sum(float(t["cpu_s"]) for t in pair)
        cores = int(pair[0]["cores"])
        loads = [float(t[key]) for t in pair for key in ("load_start", "load_end")]
        text += (f"\nTables I + II together: {minutes(wall)} wall, {minutes(cpu)} CPU "
                 f"({minutes(cpu / cores)} of CPU per core on {cores} cores); load average between "
                 f"{min(loads):g} and {max(loads):g} at their starts and ends.\n")
    return text


def render_provenance(results, profile):
    timings = load_timings(results, profile)
    commits = sorted({t["commit"] for t in timings})
    first = min(t["started"] for t in timings)
    machine = timings[0]
    return (f"Measured at commit {', '.join(commits)} (runs started from {first}) on {machine['cpu']}, "
            f"{machine['cores']} cores, {machine['memory_gib']} GiB, with `scripts/run_tables.sh {profile}`.\n")


def render_file(results, relative):
    path = os.path.join(results, relative)
    if not os.path.isfile(path):
        raise Missing(f"no file {path}")
    with open(path, encoding="utf-8") as f:
        lines = f.read().splitlines(True)
    if not relative.endswith(".md"):  # a command's text output, shown as it printed it
        return "```text\n" + "".join(lines).rstrip("\n") + "\n```\n"
    if lines and lines[0].startswith("# "):
        lines = lines[1:]
    if "## Plots\n" in lines:  # the figures live beside the file, not beside the docs
        lines = lines[:lines.index("## Plots\n")]
    while lines and not lines[0].strip():
        lines = lines[1:]
    return "".join(lines).rstrip("\n") + "\n"


def render(name, results):
    words = name.split()
    if len(words) == 2 and words[0] == "file" and "/" in words[1] and ".." not in words[1].split("/"):
        return render_file(results, words[1])
    if len(words) >= 2 and words[0] in ("table", "generalization") and "/" in words[1]:
        profile, table_id = words[1].split("/", 1)
        if words[0] == "table" and words[2:] in ([], ["notime"]):
            return render_table(results, profile, table_id, with_time=words[2:] != ["notime"])
        if words[0] == "generalization" and len(words) == 2:
            return render_generalization(results, profile, table_id)
    if len(words) == 2 and words[0] == "costs":
        return render_costs(results, words[1])
    if len(words) == 2 and words[0] == "provenance":
        return render_provenance(results, words[1])
    raise SystemExit(f"docs_numbers.py: error: unknown block '{name}'")


def write(paths, results):
    for path in paths:
        with open(path, encoding="utf-8") as f:
            text = f.read()
        missing = []

        def fill(match):
            try:
                body = render(match["name"], results)
            except Missing as why:
                missing.append(f"{match['name']}: {why}")
                if match["body"].strip():
                    return match.group(0)  # an earlier run's numbers stay until this one exists
                return f"<!-- numbers: {match['name']} -->\n{NOT_RUN}<!-- /numbers -->"
            return f"<!-- numbers: {match['name']} -->\n{body}<!-- /numbers -->"

        new = MARKER.sub(fill, text)
        for line in missing:
            print(f"docs_numbers.py: {path}: kept block {line}", file=sys.stderr)
        if new != text:
            with open(path + ".tmp", "w", encoding="utf-8") as f:
                f.write(new)
            os.replace(path + ".tmp", path)
            print(f"docs_numbers.py: wrote {path}")


def check(path, results, name):
    with open(path, encoding="utf-8") as f:
        blocks = {m["name"]: m["body"] for m in MARKER.finditer(f.read())}
    if name not in blocks:
        raise SystemExit(f"docs_numbers.py: error: {path} has no block '{name}'")
    try:
        expected = render(name, results)
    except Missing as why:
        raise SystemExit(f"docs_numbers.py: error: {why}")
    if blocks[name] == expected:
        print(f"docs_numbers.py: {path}: block '{name}' matches the run in {results}")
        return 0
    sys.stdout.writelines(difflib.unified_diff(blocks[name].splitlines(True), expected.splitlines(True),
                                               f"{path} ({name})", f"the run in {results}"))
    print(f"docs_numbers.py: {path}: block '{name}' differs from the run (scripts/docs_numbers.py write)")
    return 1


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    w = sub.add_parser("write")
    w.add_argument("--results", default="results")
    w.add_argument("files", nargs="*", default=["README.md", "docs/reproduce.md"])
    c = sub.add_parser("check")
    c.add_argument("--results", required=True)
    c.add_argument("--block", required=True)
    c.add_argument("file")
    args = parser.parse_args()
    for path in getattr(args, "files", None) or [args.file]:
        if not os.path.isfile(path):
            raise SystemExit(f"docs_numbers.py: error: no file {path}")
    if args.command == "write":
        write(args.files, args.results)
        return 0
    return check(args.file, args.results, args.block)


if __name__ == "__main__":
    sys.exit(main())
