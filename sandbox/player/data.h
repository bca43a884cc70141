/* The generated data of a release (intro_data.c, written by sandbox/release/data*.py).
 * One header per part, each beside the C module that reads it. */
#ifndef DATA_H
#define DATA_H
#include "data_params.h"
#include "data_timeline.h"
#include "data_audio.h"
#include "data_render.h"
#endif
