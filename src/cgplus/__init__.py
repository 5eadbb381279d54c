"""cgplus: sequential manipulation planning on a 3D scene graph (contact graph+).

Implements Jiao et al., *Sequential Manipulation Planning on Scene Graph*.
"""

__version__ = "0.1.0"
