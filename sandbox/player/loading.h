/* Start-up progress: while the intro starts (play.c), long work reports its pieces done with
 * loading_step() (each band of a bake, gl_textures.c; each warm-up frame, play.c) and the
 * loading bar moves on. Outside the start-up (the test faces) loading_active() is 0 and
 * loading_step() does nothing. */
#ifndef LOADING_H
#define LOADING_H
#define LOADING_BANDS 8 /* a bake's steps */
int loading_active(void);
void loading_step(void);
#endif
