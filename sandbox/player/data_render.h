/* The render part of the generated data (sandbox/release/data_render.py). */
#ifndef DATA_RENDER_H
#define DATA_RENDER_H
#endif
