"""Griffe extensions of the docs build (mkdocs.yml): what static analysis cannot see alone.

Pydantic builds a model's ``__init__`` from its fields at class creation, so a config's
``:param:`` lines name parameters that no source ``def`` has; this gives griffe that signature.
"""

from __future__ import annotations

from typing import Any

import griffe


class PydanticInit(griffe.Extension):
    """Give each pydantic model the keyword ``__init__`` its fields make (griffe sees none)."""

    def on_package(self, *, pkg: griffe.Module, **kwargs: Any) -> None:
        """Add the ``__init__`` to the models of a loaded package.

        :param pkg: the package griffe loaded
        :param kwargs: the other arguments griffe passes
        """
        for cls in _classes(pkg):
            if "pydantic-model" not in cls.labels or "__init__" in cls.members:
                continue
            fields: dict[str, griffe.Parameter] = {}
            for klass in [*reversed(cls.mro()), cls]:
                for name, member in klass.members.items():
                    if "pydantic-field" in member.labels and name not in fields:
                        fields[name] = griffe.Parameter(
                            name,
                            annotation=member.annotation,
                            kind=griffe.ParameterKind.keyword_only,
                            default=member.value,
                        )
            self_param = griffe.Parameter("self", kind=griffe.ParameterKind.positional_or_keyword)
            init = griffe.Function(
                "__init__", parameters=griffe.Parameters(self_param, *fields.values()), parent=cls
            )
            cls.set_member("__init__", init)


def _classes(obj: griffe.Module | griffe.Class) -> list[griffe.Class]:
    found: list[griffe.Class] = []
    for member in obj.members.values():
        if member.is_alias:
            continue
        if isinstance(member, griffe.Class):
            found.extend([member, *_classes(member)])
        elif isinstance(member, griffe.Module):
            found.extend(_classes(member))
    return found
