"""Pure-numpy geometry: UV spheres, the skydome, Bézier profiles and seeded spaceships.

Nothing here imports moderngl; every generator returns a `Mesh` ready for upload.
"""

from sandbox.procgen.mesh import Mesh, MeshError
from sandbox.procgen.obj import read_obj, write_obj
from sandbox.procgen.ships import SHIP_PARAMS, ShipSpec, generate_ship, ship_spec_from_params
from sandbox.procgen.sphere import skydome, uv_sphere

__all__ = [
    "SHIP_PARAMS",
    "Mesh",
    "MeshError",
    "ShipSpec",
    "generate_ship",
    "read_obj",
    "ship_spec_from_params",
    "skydome",
    "uv_sphere",
    "write_obj",
]
