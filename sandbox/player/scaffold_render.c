/* SCAFFOLDING (delete when render_*.c / gl_offscreen.c exist): placeholders so the player links. */
#include <stdio.h>
#include "gl_offscreen.h"
#include "render_scene.h"
int offscreen_still(double t, int width, int height, const char *path) { (void)t; (void)width; (void)height; (void)path; fputs("intro: renderer not built yet\n", stderr); return 1; }
int scene_renderer_init(void) { return 1; }
void scene_renderer_draw(const WorldState *world, int width, int height) { (void)world; (void)width; (void)height; }
void scene_renderer_free(void) {}
