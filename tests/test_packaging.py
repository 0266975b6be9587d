"""Every third-party package the code imports is declared in pyproject.toml, so a fresh install runs it.

(tqdm was imported by `learn-hil train` and `experiment` without being declared: on a fresh machine both
crashed with ModuleNotFoundError while the tests, which never reach those imports, stayed green.)
"""

from __future__ import annotations

import ast
import re
import sys
import tomllib
from importlib import metadata
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def imported_top_modules(folder: Path) -> set[str]:
    mods: set[str] = set()
    for path in folder.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                mods.update(a.name.split(".")[0] for a in node.names)
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                mods.add(node.module.split(".")[0])
    return mods - set(sys.stdlib_module_names) - {"learn_hil"}


def declared(requirements: list[str]) -> set[str]:
    return {re.split(r"[<>=!~\[; ]", r, maxsplit=1)[0].lower().replace("_", "-") for r in requirements}


def test_every_imported_package_is_declared():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    deps = declared(project["dependencies"])
    extras = {name: declared(reqs) for name, reqs in project["optional-dependencies"].items()}
    owners = metadata.packages_distributions()
    for folder, allowed in (("learn_hil", deps | extras["ray"]), ("tests", deps | extras["test"] | extras["ray"])):
        missing = {}
        for mod in imported_top_modules(ROOT / folder):
            if (ROOT / folder / f"{mod}.py").exists():
                continue  # a sibling module of the tests
            dists = {d.lower().replace("_", "-") for d in owners.get(mod, [mod])}  # not installed: its own name
            if not dists & allowed:
                missing[mod] = sorted(dists)
        assert not missing, f"{folder}/ imports packages pyproject.toml does not declare: {missing}"
