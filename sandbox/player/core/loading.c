/* The loading bar's counters (core/loading.h). */
#include "core/loading.h"

static int active, done, total;
static void (*redraw)(void);

void loading_begin(int pieces, void (*draw)(void)) {
    total = pieces, done = 0, redraw = draw, active = 1;
    redraw();
}

void loading_end(void) { active = 0; }

int loading_active(void) { return active; }

void loading_step(int pieces) {
    if (!active) return;
    done += pieces;
    redraw();
}

double loading_fraction(void) { return total ? (double)done / total : 1.0; }
