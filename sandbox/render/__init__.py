"""Per-object draw code: planets and clouds, instanced ship fleets, skydome and sun.

`SceneRenderer` draws a `WorldState` into the bound framebuffer; `render_ship_grid` and
`write_ship_obj` serve `sandbox ships`.
"""

from sandbox.render.scene import RenderStats, SceneRenderer
from sandbox.render.ship_grid import render_ship_grid, write_ship_obj

__all__ = ["RenderStats", "SceneRenderer", "render_ship_grid", "write_ship_obj"]
