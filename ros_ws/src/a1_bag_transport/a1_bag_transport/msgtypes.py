"""Message classes by type name ('pkg/msg/Type'), for nodes that handle any topic."""

from __future__ import annotations

import importlib


def get_message(type_name: str):
    package, kind, name = type_name.split("/")
    return getattr(importlib.import_module(f"{package}.{kind}"), name)
