"""Check roadfrf's imports: no cycle, and no stage pointing back at a later one.

Usage: ``python tools/check_imports.py [PACKAGE]`` (default ``roadfrf``).

**Layers.** The package's folders are the pipeline's stages, each allowed to
import only itself and the stages before it (:data:`LAYERS`, first to
last). The one exception: ``roadfrf.plot`` imported inside a function (a
lazy ``.plot()`` helper of a result), since matplotlib is optional and the
figure is asked for by the user of a result, not by the numerics.

**Cycles.**
The import graph comes from grimp, the graph builder of import-linter: it
reads every ``import`` statement of the package's modules, those inside
functions and ``if TYPE_CHECKING:`` blocks included. Each strongly connected
set of modules is a knot of cycles; for every import inside such a set the
shortest way back to its importer is printed, once per distinct cycle, with
the file lines that make it. Exit status 1 when a cycle is found, else 0.
"""

from __future__ import annotations

import importlib.util
import sys
from functools import cache
from pathlib import Path

import grimp

#: The stages, first to last: a module may import its own stage and those before it.
LAYERS: tuple[tuple[str, ...], ...] = (
    ("errors", "limits", "_compat", "_version", "threads", "vocabulary", "spectra", "progress"),
    ("records",),
    ("model",),
    ("simulation",),
    ("calibration",),
    ("estimation",),
    ("assessment",),
    ("io",),
    ("field",),
    ("plot",),
    ("survey", "study"),
    ("cli",),
)
#: Imported lazily (inside a function) from any stage.
LAZY_FROM_ANYWHERE = ("plot",)


def layer_of(module: str, package: str) -> int | None:
    """The index in :data:`LAYERS` of a module's stage; None for the package itself."""
    parts = module.split(".")
    if len(parts) < 2:
        return None
    for k, stage in enumerate(LAYERS):
        if parts[1] in stage:
            return k
    raise SystemExit(f"{module}: its stage {parts[1]!r} is not in LAYERS of {__file__}")


@cache
def _source_lines(module: str) -> list[str]:
    """The source lines of a module of the package."""
    top, *rest = module.split(".")
    root = Path(importlib.util.find_spec(top).submodule_search_locations[0])  # not imported
    path = root.joinpath(*rest)
    path = path / "__init__.py" if path.is_dir() else path.with_suffix(".py")
    return path.read_text(encoding="utf-8").splitlines()


def _indented(module: str, line_number: int) -> bool:
    """Whether a module's import at ``line_number`` is inside a function or class."""
    line = _source_lines(module)[line_number - 1]
    return line != line.lstrip()


def back_imports(graph, package: str) -> list[str]:
    """Every import of a later stage by an earlier one, as one line each."""
    found = []
    for importer in sorted(graph.modules):
        here = layer_of(importer, package)
        if here is None:
            continue
        for imported in sorted(graph.find_modules_directly_imported_by(importer)):
            there = layer_of(imported, package)
            if there is None or there <= here:
                continue
            for detail in graph.get_import_details(importer=importer, imported=imported):
                number = detail["line_number"]
                lazy = _indented(importer, number)
                if lazy and imported.split(".")[1] in LAZY_FROM_ANYWHERE:
                    continue
                found.append(
                    f"{importer} line {number} imports {imported}, a later stage:"
                    f" {detail['line_contents'].strip()}"
                )
    return found


def strongly_connected(graph) -> list[list[str]]:
    """The graph's strongly connected sets of two or more modules (Tarjan, iterative)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    on_stack: set[str] = set()
    stack: list[str] = []
    found: list[list[str]] = []
    counter = 0
    for root in sorted(graph.modules):
        if root in index:
            continue
        work = [(root, iter(sorted(graph.find_modules_directly_imported_by(root))))]
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on_stack.add(root)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is not None:
                if child not in index:
                    index[child] = low[child] = counter
                    counter += 1
                    stack.append(child)
                    on_stack.add(child)
                    work.append(
                        (child, iter(sorted(graph.find_modules_directly_imported_by(child))))
                    )
                elif child in on_stack:
                    low[node] = min(low[node], index[child])
                continue
            work.pop()
            if work:
                parent = work[-1][0]
                low[parent] = min(low[parent], low[node])
            if low[node] == index[node]:
                members = []
                while True:
                    m = stack.pop()
                    on_stack.discard(m)
                    members.append(m)
                    if m == node:
                        break
                if len(members) > 1:
                    found.append(sorted(members))
    return found


def cycles(graph) -> list[tuple[str, ...]]:
    """One shortest cycle through each import that lies inside a strongly connected set."""
    seen: set[tuple[str, ...]] = set()
    out: list[tuple[str, ...]] = []
    for members in strongly_connected(graph):
        inside = set(members)
        for importer in members:
            for imported in sorted(graph.find_modules_directly_imported_by(importer) & inside):
                back = graph.find_shortest_chain(importer=imported, imported=importer)
                cycle = (importer, *back)  # ends where it starts
                ring = cycle[:-1]
                k = ring.index(min(ring))
                key = ring[k:] + ring[:k]
                if key not in seen:
                    seen.add(key)
                    out.append(key + (key[0],))
    return out


def describe(graph, cycle: tuple[str, ...]) -> str:
    """The cycle as one line per import, each with the line of source that makes it."""
    lines = [" -> ".join(cycle)]
    for importer, imported in zip(cycle[:-1], cycle[1:], strict=True):
        for detail in graph.get_import_details(importer=importer, imported=imported):
            lines.append(
                f"    {importer} line {detail['line_number']}: {detail['line_contents'].strip()}"
            )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Print the import cycles and back imports of the package in ``argv``; return the status.

    Parameters
    ----------
    argv : list of str, optional
        Command-line arguments: at most one package name. ``sys.argv[1:]`` by default.

    Returns
    -------
    int
        1 when the package has an import cycle or a stage imports a later one, else 0.
    """
    argv = sys.argv[1:] if argv is None else argv
    package = argv[0] if argv else "roadfrf"
    graph = grimp.build_graph(package, cache_dir=None)
    found = cycles(graph)
    for cycle in found:
        print(describe(graph, cycle))
    if found:
        print(f"{len(found)} import cycle{'s' if len(found) != 1 else ''} in {package}")
    else:
        print("no import cycle")
    back = back_imports(graph, package)
    for line in back:
        print(line)
    if back:
        print(f"{len(back)} import{'s' if len(back) != 1 else ''} of a later stage in {package}")
    else:
        print("no stage imports a later one")
    return 1 if found or back else 0


if __name__ == "__main__":
    sys.exit(main())
