"""The public API documents itself: help() has something to say about every public name."""

import inspect

import gelcrawl


def test_every_public_name_has_a_docstring():
    for name in gelcrawl.__all__:
        if name == "__version__":
            continue
        obj = getattr(gelcrawl, name)
        assert inspect.getdoc(obj), name
        if inspect.isclass(obj):
            for attr, member in vars(obj).items():
                if not attr.startswith("_") and (inspect.isfunction(member) or isinstance(member, (property, classmethod))):
                    assert inspect.getdoc(member), f"{name}.{attr}"
    assert "SolverError" in (inspect.getdoc(gelcrawl.run) or "")
