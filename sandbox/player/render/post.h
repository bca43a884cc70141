/* The post-processing chain (mirrors sandbox/render/post.py): the scene into a multisampled
 * rgba16f target, resolved into a mipmapped texture and a depth texture, then each post
 * object a fullscreen pass reading the frame so far as u_scene, the last into the target. */
#ifndef RENDER_POST_H
#define RENDER_POST_H
#include "render/frame.h"
#include "timeline/state.h"

/* Make (or resize) the scene target and bind it; 0 on success. */
int post_begin(int width, int height);
/* Resolve the scene and run `passes` (post objects, in scene order), the last one into
 * `target`, which is bound afterwards. Returns the draw calls. */
int post_finish(const Frame *frame, const ObjectState *const *passes, int count, GLuint target);
void post_free(void);
#endif
