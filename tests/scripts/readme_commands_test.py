#!/usr/bin/env python3
"""The README's command list against the CLI's own help: every command and subcommand eqbench has
is listed, and every command and flag listed exists. Usage: readme_commands_test.py EQBENCH README.md"""
import re
import subprocess
import sys


def help_of(eqbench, words):
    done = subprocess.run([eqbench, *words, "--help"], capture_output=True, text=True)
    if done.returncode != 0:
        raise SystemExit(f"readme_commands_test: `eqbench {' '.join(words)} --help` failed: {done.stderr.strip()}")
    return done.stdout


def subcommands(help_text):
    if "Subcommands:" not in help_text:
        return []
    block = help_text.split("Subcommands:", 1)[1]
    return re.findall(r"^  ([a-z][a-z0-9-]*)\s", block, re.M)


def flags(help_text):
    return set(re.findall(r"(--[a-z][a-z0-9-]*)", help_text))


def main():
    eqbench, readme = sys.argv[1], sys.argv[2]
    with open(readme, encoding="utf-8") as f:
        text = f.read()
    section = re.search(r"^## The command line\n(.*?)^## ", text, re.M | re.S)
    if not section:
        raise SystemExit("readme_commands_test: README.md has no '## The command line' section")
    listed = re.findall(r"^eqbench (.*)$", section.group(1), re.M)
    problems = []
    documented = set()
    top = help_of(eqbench, [])
    for command in subcommands(top):
        words = [command]
        subs = subcommands(help_of(eqbench, words))
        commands = [[command, sub] for sub in subs] if subs else [words]
        for words in commands:
            documented.add(" ".join(words))
    seen = set()
    for line in listed:
        tokens = line.split()
        words = tokens[:1]
        if tokens[0] not in subcommands(top):
            problems.append(f"README lists `eqbench {tokens[0]}`, which eqbench does not have")
            continue
        if subcommands(help_of(eqbench, words)):
            if len(tokens) < 2 or tokens[1] not in subcommands(help_of(eqbench, words)):
                problems.append(f"README lists `eqbench {' '.join(tokens[:2])}`, which eqbench does not have")
                continue
            words = tokens[:2]
        seen.add(" ".join(words))
        known = flags(help_of(eqbench, words))
        for flag in re.findall(r"(--[a-z][a-z0-9-]*)", line):
            if flag not in known:
                problems.append(f"README's `eqbench {' '.join(words)}` has {flag}, which its --help does not")
    for command in sorted(documented - seen):
        problems.append(f"`eqbench {command}` is missing from the README's command list")
    for problem in problems:
        print(problem)
    print(f"readme_commands_test: {len(listed)} README lines, {len(documented)} commands, {len(problems)} problems")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
