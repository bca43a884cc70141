/* The test faces' output files (as sandbox/cli/outputs.py takes care of the sandbox's):
 * written beside the target as `path`.partial and renamed over it once complete, so a full
 * disk or a failed write keeps the old file and leaves nothing half-written behind. */
#ifndef APP_OUTPUTS_H
#define APP_OUTPUTS_H
#include <stdio.h>
/* `write` fills the file (0 on success); 0 when `path` holds it, else 1 with a message naming
 * `path` and `what` ("the image", "the WAV file"). */
int output_file(const char *path, const char *what, int (*write)(FILE *out, const void *data),
                const void *data);
#endif
