"""help() documents every entry: each public name of qdgrasp and qdgrasp.qd has a docstring, and
`python3 -c "import qdgrasp; help(qdgrasp)"` prints them."""
import inspect
import pydoc

import qdgrasp
from qdgrasp import qd


def entries(module, names):
    for name in names:
        obj = getattr(module, name)
        if isinstance(obj, (list, tuple, str)):
            continue  # STATUS_NAMES, __version__
        yield name, obj


def test_every_entry_has_a_docstring():
    missing = []
    for module, names in ((qdgrasp, qdgrasp.__all__), (qd, [n for n in dir(qd) if not n.startswith("_")])):
        for name, obj in entries(module, names):
            if not (inspect.getdoc(obj) or "").strip():
                missing.append(f"{module.__name__}.{name}")
            if inspect.isclass(obj):
                for member, value in vars(obj).items():
                    if member.startswith("_") or not callable(value) and not isinstance(value, property):
                        continue
                    if not (inspect.getdoc(getattr(obj, member)) or "").strip():
                        missing.append(f"{module.__name__}.{name}.{member}")
    assert missing == []


def test_help_renders_every_entry():
    text = pydoc.render_doc(qdgrasp, renderer=pydoc.plaintext)
    for name in qdgrasp.__all__:
        assert name in text, name
    assert "evaluate_genomes(" in text and "GridArchive" in pydoc.render_doc(qd, renderer=pydoc.plaintext)
