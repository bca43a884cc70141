/* The generated data of a release (intro_data.c, written by sandbox/release/data*.py).
 * One header per part, each beside the C module that reads it. */
#ifndef DATA_H
#define DATA_H
#include "data/params.h"
#include "data/timeline.h"
#include "data/audio.h"
#include "data/render.h"
#endif
