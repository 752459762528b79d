"""Loading the documents of a run: a ``kind: scenario``, its controller (``kind: mpc``, with
``extends`` chains) and its robot (``kind: robot``), with overrides applied;.

Overrides: the scenario's ``overrides`` apply to the controller document; ``--set`` keys
apply to the scenario, or with the prefix ``controller.`` / ``robot.`` to those documents.
Every error names the file, line and column where the offending value stands (a scenario
override's error points at the override).  Which model family the documents describe (the
walking point mass or Pepper's two point masses) is decided by the controller's
``model.type``; each family validates the three documents with its own spec models.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from ..errors import Diagnostic, SpecError
from ..paths import shipped_like, shipped_spec
from .overrides import parse_override, set_value
from .yaml_loader import Document, Mark, load_file


@dataclass
class Documents:
    scenario: Document
    controller: Document
    robot: Document | None  # None for a family without robots
    chain: list[Path]  # the controller files read, the variant first

    def files(self) -> dict[str, Path]:
        """Every file read: scenario.yaml, controller.yaml (.extends.yaml ...), robot.yaml."""
        files = {"scenario.yaml": Path(self.scenario.source)}
        if self.robot is not None:
            files["robot.yaml"] = Path(self.robot.source)
        files.update({"controller" + ".extends" * i + ".yaml": p for i, p in enumerate(self.chain)})
        return files

    def as_dict(self) -> dict[str, Document]:
        docs = {"scenario": self.scenario, "controller": self.controller}
        return docs if self.robot is None else {**docs, "robot": self.robot}


def check_kind(doc: Document, kind: str) -> None:
    if not isinstance(doc.data, dict):
        raise SpecError([doc.error((), f"expected a mapping with 'kind: {kind}'")])
    if doc.data.get("kind") != kind:
        raise SpecError([doc.error(("kind",), f"expected kind: {kind}, got {doc.data.get('kind')!r}", prefer_key=False)])


def referenced(doc: Document, path: tuple, name: str) -> Path:
    """The file ``name`` that ``doc`` refers to at ``path``: relative to ``doc``'s file, else
    a shipped spec by name (``robots/hrp2``, ``wpg04/controller``)."""
    base = Path(doc.source).parent
    p = base / name
    if p.is_file():
        return p
    found = shipped_spec(name)
    if found is not None:
        return found
    like = shipped_like(name)
    hint = f"; shipped: {', '.join(like)}" if like else " (nor a shipped spec: see `hmt list`)"
    raise SpecError([doc.error(path, f"no such file: {name} (relative to {base}){hint}", prefer_key=False)])


def _leaves(node, path: tuple):
    """``(path, value)`` of every non-mapping value below ``node`` (``{gait: {steps: 2}}``
    and ``{gait.steps: 2}`` both set ``gait.steps`` only)."""
    if isinstance(node, dict):
        for key, value in node.items():
            yield from _leaves(value, path + (key,))
    else:
        yield path, node


def target_of(key: str) -> tuple[str, str]:
    """The document a dotted override key sets (``controller.``, ``robot.``, else the
    scenario) and the key inside it."""
    head, _, rest = key.partition(".")
    return (head, rest) if head in ("controller", "robot") and rest else ("scenario", key)


def apply_scenario_keys(docs: Documents, path: tuple) -> None:
    """Set the dotted keys found below ``path`` of the scenario (its ``plant``) in the
    documents, as ``--set`` would; their errors point at the scenario's keys."""
    node = docs.scenario.data
    for part in path:
        node = node.get(part) if isinstance(node, dict) else None
    for where, value in _leaves(node or {}, path):
        target, key = target_of(".".join(str(p) for p in where[len(path):]))
        here = docs.scenario.mark(where, prefer_key=True)
        doc = getattr(docs, target)
        if doc is None:
            raise SpecError([Diagnostic(here, ".".join(map(str, where)), "this controller's model has no robot")])
        set_value(doc, key, value, here)


def load_controller(path: Path, chain: list[Path] | None = None) -> Document:
    """A ``kind: mpc`` document; with ``extends: base.yaml`` the base's document with this
    one's top-level keys replacing the base's, except ``tasks``, which are merged by name (a
    variant adds or replaces tasks).  Every value keeps the mark of the file it comes from.
    ``chain`` receives the files read, the variant first."""
    chain = [] if chain is None else chain
    doc = load_file(path)
    check_kind(doc, "mpc")
    chain.append(Path(path))
    base_name = doc.data.get("extends")
    if base_name is None:
        return doc
    if not isinstance(base_name, str):
        raise SpecError([doc.error(("extends",), "expected a file name", prefer_key=False)])
    base_path = referenced(doc, ("extends",), base_name)
    if base_path.resolve() in {p.resolve() for p in chain}:
        raise SpecError([doc.error(("extends",), "a controller extends itself", prefer_key=False)])
    base = load_controller(base_path, chain)
    data = dict(base.data)
    for key, value in doc.data.items():
        if key == "extends":
            continue
        if key == "tasks" and isinstance(value, dict) and isinstance(data.get("tasks"), dict):
            data["tasks"] = {**data["tasks"], **value}
        else:
            data[key] = value
    # base marks first, the variant's replace them; the robot stays relative to the base
    merged = Document(data, doc.source, {**base.key_marks, **doc.key_marks}, {**base.value_marks, **doc.value_marks})
    if "robot" not in doc.data and isinstance(base.data.get("robot"), str):
        data["robot"] = str(referenced(base, ("robot",), base.data["robot"]).resolve())
    return merged


def model_type(cdoc: Document) -> str | None:
    """The controller's ``model.type`` as written (validation reports it if it is wrong)."""
    model = cdoc.data.get("model") if isinstance(cdoc.data, dict) else None
    return model.get("type") if isinstance(model, dict) else None


def load_documents(source: str | Path, overrides: list[str] | None = None,
                   needs_robot: Callable[[object], bool] = lambda model_type: True) -> Documents:
    """The scenario, controller and robot documents with every override applied (raises
    :class:`SpecError`); ``needs_robot(model_type)`` tells whether the controller's family
    has robots (without one, a robot is read only when a document names it).  The scenario's ``controller`` and ``robot`` names are read before
    validation (the family of the controller decides the scenario's spec model)."""
    per_doc: dict[str, list[tuple[str, object, Mark]]] = {"scenario": [], "controller": [], "robot": []}
    for text in overrides or []:
        key, value, here = parse_override(text)
        target, rest = target_of(key)
        per_doc[target].append((rest, value, here))
    sdoc = load_file(source)
    check_kind(sdoc, "scenario")
    for override in per_doc["scenario"]:
        set_value(sdoc, *override)
    controller = sdoc.data.get("controller")
    if not isinstance(controller, str):
        raise SpecError([sdoc.error(("controller",) if "controller" in sdoc.data else (),
                                    "expected 'controller': a kind: mpc file or a shipped name", prefer_key=False)])
    chain: list[Path] = []
    cdoc = load_controller(referenced(sdoc, ("controller",), controller), chain)
    for path, value in _leaves(sdoc.data.get("overrides") or {}, ("overrides",)):
        set_value(cdoc, ".".join(str(p) for p in path[1:]), value, sdoc.mark(path, prefer_key=False))
    for override in per_doc["controller"]:
        set_value(cdoc, *override)
    robot = sdoc.data.get("robot")
    if robot is None and "robot" not in cdoc.data and not needs_robot(model_type(cdoc)):
        if per_doc["robot"]:
            key, _, here = per_doc["robot"][0]
            raise SpecError([Diagnostic(here, f"robot.{key}", "this controller's model has no robot")])
        return Documents(sdoc, cdoc, None, chain)
    if isinstance(robot, str):
        rdoc = load_file(referenced(sdoc, ("robot",), robot))
    else:
        name = cdoc.data.get("robot")
        if not isinstance(name, str):
            raise SpecError([cdoc.error(("robot",) if "robot" in cdoc.data else (),
                                        "expected 'robot': a kind: robot file", prefer_key=False)])
        rdoc = load_file(referenced(cdoc, ("robot",), name))
    check_kind(rdoc, "robot")
    for override in per_doc["robot"]:
        set_value(rdoc, *override)
    return Documents(sdoc, cdoc, rdoc, chain)
