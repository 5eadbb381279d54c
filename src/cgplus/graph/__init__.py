"""The contact graph+ (paper section II): nodes, supporting relations, attributes."""

from .contact_graph import ROOT, ContactGraph, ObjectNode
from .resting import RestingFace
from .surfaces import GROUND, Surface

__all__ = ["ROOT", "ContactGraph", "ObjectNode", "RestingFace", "Surface", "GROUND"]
