"""DESIGN.md's dependency arrows, checked on the targets CMake defines (build/link_graph.tsv, written
by cmake/EqbenchLinkGraph.cmake): datasets use nothing above them, evaluators only datasets, plugins
only the SDK and plugins/ helper libraries, the SDK nothing of the project, the harness core no
plugins/ library, no cycle, and the report side (tables, plots) neither the runner, the plugin host
nor the LibTorch latent backend. Usage: layering_test.py BUILD/link_graph.tsv"""
import sys

# What the report side must not reach, directly or through another target (issue 16's sideways links).
REPORT_SIDE = ["eqbench_report", "eqbench_report_plots", "eqbench_si_plots", "eqbench_plots"]
NOT_FOR_REPORTS = ["eqbench_runner", "eqbench_plugin_host", "eqbench_latent", "eqbench_latent_torch"]
# The one harness folder allowed a plugins/ helper: the Python module exposes rl_common's window features.
HARNESS_USING_PLUGIN_HELPERS = "harness/python"


def read_graph(path):
    graph = {}
    with open(path, encoding="utf-8") as f:
        for number, line in enumerate(f, 1):
            fields = line.rstrip("\n").split("\t")
            if len(fields) != 3:
                raise SystemExit(f"{path}:{number}: expected 3 tab-separated fields, got {len(fields)}")
            target, folder, deps = fields
            graph[target] = (folder, [d for d in deps.split(";") if d])
    return graph


def top(folder):
    return folder.split("/")[0]


def reachable(graph, start):
    seen, stack = set(), list(graph[start][1])
    while stack:
        t = stack.pop()
        if t in seen or t not in graph:
            continue
        seen.add(t)
        stack.extend(graph[t][1])
    return seen


def violations(graph):
    found = []
    for target, (folder, deps) in graph.items():
        for dep in deps:
            if dep not in graph:
                continue
            dep_folder = graph[dep][0]
            where = f"{target} ({folder}) links {dep} ({dep_folder})"
            if top(folder) == "datasets" and top(dep_folder) != "datasets":
                found.append(f"{where}: datasets/ uses nothing of the project above it")
            elif top(folder) == "evaluators" and top(dep_folder) not in ("datasets", "evaluators"):
                found.append(f"{where}: evaluators/ use only datasets/")
            elif top(folder) == "plugins" and top(dep_folder) != "plugins" and dep_folder != "harness/sdk":
                found.append(f"{where}: plugins see only the SDK and plugins/ helper libraries")
            elif folder == "harness/sdk":
                found.append(f"{where}: the SDK includes no harness internals")
            elif (top(folder) == "harness" and not folder.startswith(HARNESS_USING_PLUGIN_HELPERS)
                  and top(dep_folder) == "plugins"):
                found.append(f"{where}: the harness core names no plugin")
    for target in graph:
        if target in reachable(graph, target):
            found.append(f"{target} reaches itself: a dependency cycle")
    for target in REPORT_SIDE:
        if target not in graph:
            found.append(f"{target}: missing from the link graph (renamed? update this test)")
            continue
        for bad in sorted(reachable(graph, target) & set(NOT_FOR_REPORTS)):
            found.append(f"{target} reaches {bad}: the report side links no runner, plugin host or torch latent")
    return found


def self_test():
    """Every rule fires on a graph made to break it, so a passing run means something."""
    bad = {
        "eqbench_datasets": ("datasets", ["eqbench_eye"]),
        "eqbench_eye": ("evaluators/eye", ["eqbench_store"]),
        "eqbench_sdk": ("harness/sdk", ["eqbench_store"]),
        "eqbench_store": ("harness/store", ["eqbench_rl_common"]),
        "eqbench_rl_common": ("plugins/rl_common", ["eqbench_sdk", "eqbench_runner"]),
        "eqbench_runner": ("harness/runner", []),
        "eqbench_plugin_host": ("harness/plugin_host", []),
        "eqbench_report": ("harness/report", ["eqbench_store"]),
        "eqbench_plots": ("harness/plots", []),
        "eqbench_si_plots": ("harness/plots", []),
        "eqbench_report_plots": ("harness/plots", ["eqbench_report", "eqbench_rl_common"]),
    }
    messages = "\n".join(violations(bad))
    for needle in ["datasets/ uses nothing", "evaluators/ use only", "the SDK includes no",
                   "harness core names no plugin", "plugins see only the SDK", "a dependency cycle",
                   "eqbench_report_plots reaches eqbench_runner"]:
        if needle not in messages:
            raise SystemExit(f"self-test: the rule '{needle}' did not fire on a graph that breaks it:\n{messages}")


def main():
    if len(sys.argv) != 2:
        raise SystemExit("usage: layering_test.py BUILD/link_graph.tsv")
    self_test()
    graph = read_graph(sys.argv[1])
    found = violations(graph)
    for message in found:
        print(message)
    if found:
        raise SystemExit(1)
    print(f"{len(graph)} targets, {sum(len(d) for _, d in graph.values())} links: every arrow points down")


if __name__ == "__main__":
    main()
