/* The scene renderer (mirrors sandbox/render/scene.py): bakes the textures, builds the
 * meshes and programs once, then draws the world at t into the bound framebuffer. */
#ifndef RENDER_SCENE_H
#define RENDER_SCENE_H
#include "timeline/state.h"

int scene_renderer_init(void); /* needs a current GL 3.3 context; 0 on success */
void scene_renderer_draw(const WorldState *world, int width, int height);
void scene_renderer_free(void);
#endif
