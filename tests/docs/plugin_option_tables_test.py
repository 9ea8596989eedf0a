#!/usr/bin/env python3
"""The plugins' option tables in docs/*.md against `eqbench list --json`: every option of every
plugin eqbench lists is documented, every documented option exists, and its default, range and
origin (paper or ours, where the plugin states one) are the code's. Usage: plugin_option_tables_test.py EQBENCH DOCS_FOLDER

An option table is a Markdown table whose header is `| option | default | range | from | meaning |`
(docs/plugins.md, "Documenting a plugin's options"). It documents the plugins named in backticks
in the nearest heading above it that names any; for a plugin and an option, the row of the table
naming the fewest plugins wins (a plugin's own table restates what differs from a shared one)."""
import json
import math
import os
import re
import subprocess
import sys

HEADER = ["option", "default", "range", "from", "meaning"]


def plugins_of_eqbench(eqbench):
    env = dict(os.environ)
    env.pop("EQBENCH_PLUGIN_PATH", None)  # the plugins built beside eqbench, nothing else
    done = subprocess.run([eqbench, "list", "--json"], capture_output=True, text=True, env=env)
    if done.returncode != 0:
        raise SystemExit(f"plugin_option_tables_test: `eqbench list --json` failed: {done.stderr.strip()}")
    listed = json.loads(done.stdout)
    if listed["problems"]:
        raise SystemExit(f"plugin_option_tables_test: eqbench refused plugins: {listed['problems']}")
    return {plugin["name"]: {option["name"]: option for option in plugin["options"]} for plugin in listed["plugins"]}


def cells(line):
    return [cell.strip() for cell in re.split(r"(?<!\\)\|", line.strip())[1:-1]]


def option_rows(path, plugin_names):
    """(plugins, row cells, where) of every option-table row in the file."""
    rows = []
    current = []
    lines = open(path, encoding="utf-8").read().split("\n")
    i = 0
    while i < len(lines):
        line = lines[i]
        if line.startswith("#"):
            named = [name for name in re.findall(r"`([^`]+)`", line) if name in plugin_names]
            if named:
                current = named
        elif line.startswith("|") and cells(line) == HEADER:
            where = f"{os.path.basename(path)}:{i + 1}"
            if not current:
                raise SystemExit(f"plugin_option_tables_test: {where}: an option table under no heading naming a plugin")
            i += 2  # the header's |---| line
            while i < len(lines) and lines[i].startswith("|"):
                rows.append((tuple(current), cells(lines[i]), f"{os.path.basename(path)}:{i + 1}"))
                i += 1
            continue
        i += 1
    return rows


def number(text):
    return float(text.replace(",", "").replace("−", "-"))


def default_text_matches(text, option):
    if option["required"]:
        return text == "required"
    value = option["default"]
    if option["type"] == "bool":
        return text == ("true" if value else "false")
    if option["type"] in ("int", "double"):
        try:
            return math.isclose(number(text), value, rel_tol=1e-12, abs_tol=0.0)
        except ValueError:
            return False
    return text == f"`{value}`"


def range_text_matches(text, option):
    if option["type"] == "bool":
        return text == "true, false"
    if option["type"] == "file":
        return text == "a readable file"
    if option["type"] == "string":
        if not option["choices"]:
            return text == "any"
        return re.findall(r"`([^`]*)`", text) == option["choices"] and re.sub(r"`[^`]*`|[, ]", "", text) == ""
    low, high = option["min"], option["max"]
    try:
        if low is not None and high is not None:
            parts = text.split("–")
            return len(parts) == 2 and number(parts[0]) == low and number(parts[1]) == high
        if low is not None:
            return text.startswith("≥ ") and number(text[2:]) == low
        if high is not None:
            return text.startswith("≤ ") and number(text[2:]) == high
    except ValueError:
        return False
    return text == "any"


def origin_text_matches(text, option):
    first = text.split(" ", 1)[0]
    if option.get("origin") is None and not option["required"]:
        return True  # a schema that states no origin (written without a FieldTable): nothing to check
    return first == (option.get("origin") or "—")


def main():
    eqbench, docs = sys.argv[1], sys.argv[2]
    plugins = plugins_of_eqbench(eqbench)
    rows = []
    for name in sorted(os.listdir(docs)):
        if name.endswith(".md"):
            rows += option_rows(os.path.join(docs, name), set(plugins))
    problems = []
    # The documenting row of each (plugin, option): the most specific table's.
    chosen = {}
    for named, row, where in rows:
        if len(row) != len(HEADER):
            problems.append(f"{where}: {len(row)} cells, not {len(HEADER)}")
            continue
        match = re.fullmatch(r"`([a-z][a-z0-9_]*)`", row[0])
        if not match:
            problems.append(f"{where}: the option cell {row[0]!r} is not one `name`")
            continue
        for plugin in named:
            key = (plugin, match.group(1))
            if key in chosen and len(chosen[key][0]) == len(named):
                problems.append(f"{where}: {key[1]} of {plugin} is documented twice at the same level "
                                f"(also {chosen[key][2]})")
            if key not in chosen or len(named) < len(chosen[key][0]):
                chosen[key] = (named, row, where)
    for (plugin, key), (_, row, where) in sorted(chosen.items()):
        option = plugins[plugin].get(key)
        if option is None:
            problems.append(f"{where}: {plugin} has no option {key}")
            continue
        _, default, allowed, origin, _ = row
        if not default_text_matches(default, option):
            problems.append(f"{where}: {plugin} {key}: default {default!r}, the code's is "
                            f"{'required' if option['required'] else json.dumps(option['default'])}")
        if not range_text_matches(allowed, option):
            problems.append(f"{where}: {plugin} {key}: range {allowed!r}, the code's is min {option['min']}, "
                            f"max {option['max']}, choices {option['choices']}")
        if not origin_text_matches(origin, option):
            problems.append(f"{where}: {plugin} {key}: from {origin!r}, the code's origin is {option['origin']}")
    for plugin, options in sorted(plugins.items()):
        for key in options:
            if (plugin, key) not in chosen:
                problems.append(f"docs: {plugin}'s option {key} is in no option table")
    for problem in problems:
        print(f"plugin_option_tables_test: {problem}", file=sys.stderr)
    if problems:
        sys.exit(1)
    print(f"plugin_option_tables_test: {len(chosen)} options of {len(plugins)} plugins match the docs")


if __name__ == "__main__":
    main()
