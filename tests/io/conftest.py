"""Fixtures of the io tests: fresh deep copies of the documents of ``io_docs``."""

from __future__ import annotations

import copy

import pytest
from io_docs import GOAL, PLAN, SCENE


@pytest.fixture
def scene_doc() -> dict:
    return copy.deepcopy(SCENE)


@pytest.fixture
def goal_doc() -> dict:
    return copy.deepcopy(GOAL)


@pytest.fixture
def plan_doc() -> dict:
    return copy.deepcopy(PLAN)
