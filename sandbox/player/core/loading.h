/* Start-up progress: while the intro starts (app/play.c), long work reports its pieces done
 * with loading_step() (each band of a bake, gl/textures.c; each warm-up frame, app/play.c)
 * and the loading bar moves on. The bar's drawing is the app's: it hands its draw function to
 * loading_begin(), so the layers below never call up into the app. Outside the start-up (the
 * test faces) loading_active() is 0 and loading_step() does nothing. */
#ifndef LOADING_H
#define LOADING_H
#define LOADING_BANDS 8 /* a bake's steps */
/* Count `pieces` of work from now, redrawing the bar with `draw` at each step. */
void loading_begin(int pieces, void (*draw)(void));
void loading_end(void);
int loading_active(void);
/* `pieces` more are done (a warm-up frame weighs more than a bake band). */
void loading_step(int pieces);
/* The share of the pieces done, 0..1 (1 when there are none). */
double loading_fraction(void);
#endif
