/* The scene renderer: draw order and GL state of sandbox/render/scene.py. */
#include "render/scene.h"

#include "render/bake.h"
#include "data/render.h"
#include "gl/gl.h"
#include "gl/programs.h"
#include "gl/textures.h"
#include "core/params.h"
#include "render/flare.h"
#include "render/fleets.h"
#include "render/frame.h"
#include "render/music.h"
#include "render/objects.h"
#include "render/particles.h"
#include "render/post.h"
#include "render/planets.h"
#include "render/shadows.h"
#include "render/sky.h"

int scene_renderer_init(void) {
    if (bake_all()) return 1;
    return music_init() || sky_init() || planets_init() || fleets_init() || particles_init() ||
           flare_init() || objects_init() || shadows_init();
}

/* SceneRenderer.frame: matrices and light of one frame. */
static void frame_of(Frame *frame, const WorldState *world, int width, int height) {
    const CameraState *cam = &world->camera;
    const RenderConstants *k = &render_constants;
    view_matrix(frame->view, cam->position, cam->target, cam->up);
    projection_matrix(frame->proj, cam->fov, (double)width / (height > 1 ? height : 1), k->near,
                      k->far);
    vec3f_normalize(frame->light_dir, world->sun.direction);
    double intensity = param("light.intensity");
    const double *colour = param_values("light.color"), *ambient = param_values("light.ambient");
    for (int i = 0; i < 3; ++i) {
        frame->camera_pos[i] = cam->position[i];
        frame->light_color[i] = colour[i] * intensity;
        frame->ambient_light[i] = ambient[i];
    }
    frame->time = world->time;
    frame->width = width;
    frame->height = height;
    music_at(world->time, &frame->music);
}

/* scene.py _group: where a scene-layer shader object is drawn. */
enum { GROUP_BACKGROUND, GROUP_OPAQUE, GROUP_BLENDED };
static int group_of(const ObjectState *o) {
    if (o->blend != BLEND_OPAQUE) return GROUP_BLENDED;
    return o->mesh == MESH_FULLSCREEN ? GROUP_BACKGROUND : GROUP_OPAQUE;
}

void scene_renderer_draw(const WorldState *world, int width, int height) {
    programs_set_params(); /* the animated ones have moved since the last frame */
    Frame frame;
    frame_of(&frame, world, width, height);
    const ObjectState *domes[MAX_OBJECTS], *planets[MAX_OBJECTS], *fleets[MAX_OBJECTS];
    const ObjectState *groups[3][MAX_OBJECTS], *passes[MAX_OBJECTS];
    int nd = 0, np = 0, nf = 0, ng[3] = {0}, npass = 0;
    for (int i = 0; i < world->object_count; ++i) {
        const ObjectState *o = &world->objects[i];
        if (!o->visible) continue;
        if (o->type == OBJECT_SKYDOME) domes[nd++] = o;
        else if (o->type == OBJECT_PLANET) planets[np++] = o;
        else if (o->type == OBJECT_FLEET) fleets[nf++] = o;
        else if (o->type == OBJECT_SHADER && o->layer == LAYER_POST) passes[npass++] = o;
        else if (o->type == OBJECT_SHADER) {
            int g = group_of(o);
            groups[g][ng[g]++] = o;
        }
    }
    GLint out = 0; /* the caller's target: the post chain's last pass writes it */
    glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &out);
    if (npass && post_begin(width, height)) npass = 0;
    shadows_render(&frame, world, planets, np, fleets, nf, groups[GROUP_OPAQUE],
                   ng[GROUP_OPAQUE]); /* the sun's depth map first */
    glViewport(0, 0, width, height);
    glDepthMask(GL_TRUE); /* glClear honours the depth mask */
    glClearColor(0.0f, 0.0f, 0.0f, 1.0f);
    glClearDepth(1.0);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);

    /* skydome: far plane, no depth test or writes */
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_CULL_FACE);
    glDisable(GL_BLEND);
    glDepthMask(GL_FALSE);
    for (int i = 0; i < nd; ++i) sky_draw_dome(&frame, domes[i]);
    objects_draw(&frame, groups[GROUP_BACKGROUND], ng[GROUP_BACKGROUND], 0);

    /* sun: additive, depth-tested */
    glEnable(GL_DEPTH_TEST);
    glEnable(GL_BLEND);
    glBlendFunc(GL_ONE, GL_ONE);
    sky_draw_sun(&frame, &world->sun);

    /* planets and ships: opaque (blended while fading), depth written */
    glEnable(GL_CULL_FACE);
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    glDepthMask(GL_TRUE);
    planets_draw(&frame, planets, np);
    fleets_draw(&frame, fleets, nf, world);
    objects_draw(&frame, groups[GROUP_OPAQUE], ng[GROUP_OPAQUE], 0);
    glEnable(GL_DEPTH_TEST);
    glEnable(GL_CULL_FACE);
    glEnable(GL_BLEND);
    glDisable(GL_PROGRAM_POINT_SIZE);
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    glDepthMask(GL_TRUE);

    /* clouds alpha-blended, atmospheres added; neither writes depth */
    glDepthMask(GL_FALSE);
    planets_draw_clouds(&frame, planets, np);
    glBlendFunc(GL_ONE, GL_ONE);
    planets_draw_atmospheres(&frame, planets, np);
    particles_draw(&frame, fleets, nf, world); /* still additive, depth-tested, no writes */
    objects_draw(&frame, groups[GROUP_BLENDED], ng[GROUP_BLENDED], 0);
    glEnable(GL_DEPTH_TEST);
    glEnable(GL_CULL_FACE);
    glDisable(GL_PROGRAM_POINT_SIZE);
    glEnable(GL_BLEND);
    glBlendFunc(GL_ONE, GL_ONE);
    glDepthMask(GL_FALSE);
    flare_draw(&frame, &world->sun, width, height); /* additive, over everything */
    glDepthMask(GL_TRUE);
    if (npass) post_finish(&frame, passes, npass, (GLuint)out); /* the last pass writes `out` */
    glDisable(GL_CULL_FACE);
    glDisable(GL_BLEND);
}

void scene_renderer_free(void) {
    post_free();
    objects_free();
    music_free();
    shadows_free();
    flare_free();
    particles_free();
    fleets_free();
    ship_gpu_meshes_free();
    planets_free();
    sky_free();
    bake_free();
    fallback_textures_free();
    programs_free();
}
