"""The valid documents the io tests start from (a scene, a goal for it, a plan)."""

SCENE = {
    "format": "cgplus-scene/1",
    "name": "kitchen",
    "description": "a cabinet with a door, a table, a few things",
    "objects": [
        {  # 0
            "id": "cabinet",
            "class": "cabinet",
            "movable": False,
            "parent": "scene",
            "surface": "ground",
            "pose": {"xyz": [1.0, 0.0, 0.4]},
            "geometry": [{"type": "box", "size": [0.6, 0.4, 0.8]}],
            "surfaces": [
                {
                    "name": "top",
                    "type": "support",
                    "z": 0.4,
                    "polygon": [[-0.3, -0.2], [0.3, -0.2], [0.3, 0.2], [-0.3, 0.2]],
                },
                {"name": "inside", "type": "contain", "box": {"min": [-0.28, -0.18, -0.38], "max": [0.28, 0.18, 0.38]}},
            ],
            "status": "closed",
        },
        {  # 1
            "id": "table",
            "movable": False,
            "parent": "scene",
            "surface": "ground",
            "pose": {"xyz": [0.0, 0.0, 0.375], "rpy": [0.0, 0.0, 0.1]},
            "geometry": [{"type": "box", "size": [1.2, 0.8, 0.75]}],
        },
        {  # 2
            "id": "cup",
            "class": "cup",
            "parent": "table",
            "surface": "0:+z",
            "pose": {"xyz": [0.1, 0.0, 0.8]},
            "geometry": [{"type": "cylinder", "radius": 0.04, "height": 0.1}],
            "mass": 0.2,
        },
        {  # 3
            "id": "block",
            "parent": "cabinet",
            "surface": "inside",
            "pose": {"xyz": [1.0, 0.0, 0.07], "quat": [0, 0, 0.3826834, 0.9238795]},
            "geometry": [{"type": "box", "size": [0.1, 0.1, 0.1]}],
        },
        {  # 4
            "id": "ball",
            "parent": "cabinet",
            "surface": "top",
            "pose": {"xyz": [1.1, 0.0, 0.85]},
            "geometry": [{"type": "sphere", "radius": 0.05}],
        },
        {  # 5
            "id": "lamp",
            "parent": "table",
            "surface": "0:+z",
            "pose": {"xyz": [-0.3, 0.1, 0.8]},
            "geometry": [
                {"type": "cylinder", "radius": 0.06, "height": 0.02},
                {"type": "cone", "radius": 0.05, "height": 0.2, "pose": {"xyz": [0, 0, 0.11], "rpy": [0, 0, 0]}},
            ],
            "com": [0.0, 0.0, 0.02],
            "description": "a lamp on a plate",
        },
    ],
}

GOAL = {
    "format": "cgplus-goal/1",
    "relations": [
        {"object": "cup", "in": "cabinet"},
        {"object": "block", "on": "table"},
        {"object": "ball", "above": "scene"},
    ],
    "status": {"cabinet": "closed"},
}

PLAN = {
    "format": "cgplus-plan/1",
    "status": "solved",
    "reason": None,
    "seed": 3,
    "actions": [
        {"type": "open", "object": "cabinet"},
        {"type": "pick", "object": "cup", "from": "table"},
        {
            "type": "place",
            "object": "cup",
            "on": "cabinet",
            "surface": "inside",
            "pose": {"xyz": [0.9, 0.05, 0.07], "quat": [0, 0, 0, 1]},
        },
        {"type": "close", "object": "cabinet"},
    ],
    "goal_scene": None,
    "timings": {"structure": 0.5, "poses": 0.25, "planning": 0.125, "total": 0.875},
}
