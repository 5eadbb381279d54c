"""Geometry: primitives, transforms, signed distance, 2D regions. Knows nothing of graphs."""
