"""The contact graph+ (paper section II): nodes, supporting relations, attributes."""

from . import articulation
from .articulation import Joint, JointType
from .contact_graph import ROOT, ContactGraph, ContainerStatus, ObjectNode
from .resting import RestingFace
from .surfaces import GROUND, Surface

__all__ = [
    "Joint",
    "JointType",
    "articulation",
    "ROOT",
    "ContactGraph",
    "ContainerStatus",
    "ObjectNode",
    "RestingFace",
    "Surface",
    "GROUND",
]
